// Observer controller, clamps and the centralised law against the linear model (formation_control_core, no ROS).
#include "formation_control/design.h"
#include "formation_control/observer_controller.h"
#include "formation_control/platoon_functions.h"

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <iostream>

namespace formation_control
{
namespace
{
Design paperDesign()
{
  Design design;
  std::string error;
  EXPECT_TRUE(loadDesignFile(std::string(FIXTURE_DIR) + "/paper_section4_p1.yaml", &design, &error)) << error;
  return design;
}

Vector measurement(const Design& design, int robot, const Vector& s)
{
  return design.C[robot] * s;
}

/// Exact ZOH of the linear plant S' = A S + sum_i B_i u_i with u held over dt.
struct LinearPlant
{
  Matrix phi, gamma;  // gamma: n x 2N
  LinearPlant(const Design& design, double dt)
  {
    const int n = design.stateCount(), m = 2 * design.robotCount();
    Matrix b(n, m);
    for (int i = 0; i < design.robotCount(); ++i)
    {
      b.middleCols(2 * i, 2) = design.B[i];
    }
    Matrix augmented = Matrix::Zero(n + m, n + m);
    augmented.topLeftCorner(n, n) = design.A * dt;
    augmented.topRightCorner(n, m) = b * dt;
    const Matrix e = augmented.exp();
    phi = e.topLeftCorner(n, n);
    gamma = e.topRightCorner(n, m);
  }
};

TEST(ObserverController, OneDiscreteStepMatchesTheContinuousObserver)
{
  const Design design = paperDesign();
  ObserverController controller(design, 0);
  const Vector s = (Vector(4) << 0.3, -0.2, 0.5, -0.4).finished();
  const Vector y = measurement(design, 0, s);
  const double dt = 0.05;
  const ControllerStep step = controller.step(y, dt);
  // z0 = L pinv(C) y: here pinv(C1) y puts 0 for theta_2, so z0 = h2.
  const double z0 = s(3);
  // Continuous observer with u, y held: RK4 with 1000 substeps.
  const ObserverGains& g = design.observers[0];
  const Eigen::Vector2d u(step.applied.linear - design.nominal_speed, step.applied.angular);
  const double forcing = (g.L * design.B[0] * u + g.G * y)(0);
  double z = z0;
  const int substeps = 1000;
  const double h = dt / substeps;
  auto f = [&](double zz) { return g.E(0, 0) * zz + forcing; };
  for (int k = 0; k < substeps; ++k)
  {
    const double k1 = f(z), k2 = f(z + 0.5 * h * k1), k3 = f(z + 0.5 * h * k2), k4 = f(z + h * k3);
    z += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_NEAR(controller.observerState()(0), z, 1e-12);
  EXPECT_GT(std::abs(controller.observerState()(0) - z0), 1e-3);  // it did move
  // The demanded command is u = K z0 + W y, v = a + u(0).
  const Eigen::Vector2d expected_u = g.K * Vector::Constant(1, z0) + g.W * y;
  EXPECT_NEAR(step.demand.linear, design.nominal_speed + expected_u(0), 1e-12);
  EXPECT_NEAR(step.demand.angular, expected_u(1), 1e-12);
}

TEST(ObserverController, ZohOfATwoStateObserverMatchesTheSeries)
{
  ZohDiscretisation zoh;
  Matrix e(2, 2);
  e << -4.0, 1.0, 0.0, -6.0;
  zoh.compute(e, 0.1);
  // Gamma = sum_k E^k dt^(k+1) / (k+1)!
  Matrix gamma = Matrix::Zero(2, 2), term = Matrix::Identity(2, 2) * 0.1;
  for (int k = 1; k < 30; ++k)
  {
    gamma += term;
    term = term * e * 0.1 / (k + 1);
  }
  EXPECT_LT((zoh.Gamma - gamma).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((zoh.Ad - (e * 0.1).exp()).cwiseAbs().maxCoeff(), 1e-14);
}

struct ClosedLoopRun
{
  std::vector<double> norm;  // |S| per step
  Vector final_state;
};

// Linear plant + either the two observer controllers or the centralised law, dt = 0.05 s.
ClosedLoopRun runLinear(const Design& design, Vector s, double duration, bool decentralized,
                        std::vector<ObserverController>* controllers = nullptr)
{
  const double dt = 0.05;
  LinearPlant plant(design, dt);
  std::vector<ObserverController> local;
  if (!controllers)
  {
    for (int i = 0; i < design.robotCount(); ++i)
    {
      local.emplace_back(design, i);
    }
    controllers = &local;
  }
  CentralizedController central(design);
  ClosedLoopRun run;
  const int steps = static_cast<int>(std::lround(duration / dt));
  Vector u(2 * design.robotCount());
  for (int k = 0; k < steps; ++k)
  {
    if (decentralized)
    {
      for (int i = 0; i < design.robotCount(); ++i)
      {
        const ControllerStep step = (*controllers)[i].step(measurement(design, i, s), dt);
        u(2 * i) = step.applied.linear - design.nominal_speed;
        u(2 * i + 1) = step.applied.angular;
      }
    }
    else
    {
      const auto steps_out = central.step(s, dt);
      for (int i = 0; i < design.robotCount(); ++i)
      {
        u(2 * i) = steps_out[i].applied.linear - design.nominal_speed;
        u(2 * i + 1) = steps_out[i].applied.angular;
      }
    }
    s = plant.phi * s + plant.gamma * u;
    run.norm.push_back(s.norm());
  }
  run.final_state = s;
  return run;
}

double decayRate(const ClosedLoopRun& run, double t0, double t1)
{
  const double dt = 0.05;
  const auto i0 = static_cast<std::size_t>(t0 / dt), i1 = static_cast<std::size_t>(t1 / dt);
  return (std::log(run.norm[i1]) - std::log(run.norm[i0])) / (t1 - t0);
}

TEST(ClosedLoop, LinearLoopDecaysAtTheDesignsSlowestEigenvalue)
{
  const Design design = paperDesign();
  const Vector s0 = (Vector(4) << 0.3, -0.2, 0.5, -0.4).finished();
  // Design eigenvalues {-1.5 +- 1.5i, -0.8, -0.5, -4, -4}: after the fast modes die, |S| ~ exp(-0.5 t).
  const ClosedLoopRun decentralized = runLinear(design, s0, 25.0, true);
  const ClosedLoopRun centralized = runLinear(design, s0, 25.0, false);
  EXPECT_NEAR(decayRate(decentralized, 12.0, 22.0), -0.5, 0.02);
  EXPECT_NEAR(decayRate(centralized, 12.0, 22.0), -0.5, 0.02);
  EXPECT_LT(decentralized.final_state.norm(), 1e-4 * s0.norm() * 100);
}

TEST(ClosedLoop, ObserverConvergesToLTimesS)
{
  const Design design = paperDesign();
  std::vector<ObserverController> controllers;
  controllers.emplace_back(design, 0);
  controllers.emplace_back(design, 1);
  Vector s0 = (Vector(4) << 0.3, -0.2, 0.5, -0.4).finished();
  const ClosedLoopRun run = runLinear(design, s0, 6.0, true, &controllers);
  // Observer error e = z - L S decays at -4 (exp(-24) ~ 4e-11 relative), far faster than S (-0.5).
  // Initial errors: z0 = L pinv(C) y0 misses the other robot's heading, e0 = 0.5 theta_j.
  const double initial_error[2] = {0.5 * std::abs(s0(1)), 0.5 * std::abs(s0(0))};
  for (int i = 0; i < 2; ++i)
  {
    // Not exactly 0: the ZOH observer holds y over the period while S moves (O(dt) sampled-data residual).
    const double error = (controllers[i].observerState() - design.observers[i].L * run.final_state).norm();
    EXPECT_LT(error, 1e-3 * initial_error[i]) << "robot " << i;
  }
  EXPECT_GT(run.final_state.norm(), 1e-2);
}

TEST(ClosedLoop, EventShiftKeepsTheObserverErrorZero)
{
  const Design design = paperDesign();
  const Vector s0 = (Vector(4) << 0.3, -0.2, 0.5, -0.4).finished();
  // A heading change of 0.4 rad and a jump of h as the broadcaster would report them.
  const Vector h_jump = (Vector(2) << -1.0, 0.5).finished();
  const double heading_change = 0.4;
  Vector s_jump(4);
  s_jump.head(2).setConstant(-heading_change);
  s_jump.tail(2) = h_jump;
  double peak_with = 0.0, peak_without = 0.0;
  for (int shift = 0; shift < 2; ++shift)
  {
    std::vector<ObserverController> controllers;
    controllers.emplace_back(design, 0);
    controllers.emplace_back(design, 1);
    ClosedLoopRun run = runLinear(design, s0, 10.0, true, &controllers);
    const Vector s_event = run.final_state + s_jump;
    for (int i = 0; i < 2; ++i)
    {
      if (shift)
      {
        controllers[i].applyEventJump(h_jump, heading_change);
      }
      const double error = (controllers[i].observerState() - design.observers[i].L * s_event).norm();
      if (shift)
      {
        EXPECT_LT(error, 1e-4) << "robot " << i;  // the small sampled-data residual before the event
      }
      else
      {
        EXPECT_GT(error, 0.1) << "robot " << i;
      }
    }
    // After the event the decentralised loop with the shift follows the centralised one from s_event.
    const ClosedLoopRun after = runLinear(design, s_event, 5.0, true, &controllers);
    const ClosedLoopRun reference = runLinear(design, s_event, 5.0, false);
    double peak = 0.0;
    for (std::size_t k = 0; k < after.norm.size(); ++k)
    {
      peak = std::max(peak, std::abs(after.norm[k] - reference.norm[k]));
    }
    (shift ? peak_with : peak_without) = peak;
  }
  // With the shift the two loops differ only by the sampled-data effects of the rounded gains.
  std::cout << "event: peak |S| deviation from the centralised loop, with shift " << peak_with << ", without "
            << peak_without << std::endl;
  EXPECT_LT(peak_with, 2e-3);
  EXPECT_GT(peak_without, 10.0 * peak_with);
}

TEST(ClosedLoop, WrapShiftKeepsTheObserverErrorZero)
{
  // theta_bar_1 wraps by -2 pi (robot1 turned through pi), theta_bar_2 by +2 pi, and h by H's theta_bar columns
  // times that: the jump of S the broadcast's wrap counters give, which applyStateJump must turn into the same jump
  // of L S. (Both wrap: in this design each robot's L S does not see the other robot's wrap alone.)
  const Design design = paperDesign();
  const Vector s0 = (Vector(4) << 0.3, -0.2, 0.5, -0.4).finished();
  Vector s_jump(4);
  s_jump.head(2) << -2.0 * M_PI, 2.0 * M_PI;
  s_jump.tail(2) = design.H().rightCols(2) * s_jump.head(2);
  std::vector<ObserverController> controllers;
  controllers.emplace_back(design, 0);
  controllers.emplace_back(design, 1);
  const ClosedLoopRun run = runLinear(design, s0, 10.0, true, &controllers);
  const Vector s_wrapped = run.final_state + s_jump;
  for (int i = 0; i < 2; ++i)
  {
    const Matrix& L = design.observers[i].L;
    const double error_without = (controllers[i].observerState() - L * s_wrapped).norm();
    controllers[i].applyStateJump(s_jump);
    const double error_with = (controllers[i].observerState() - L * s_wrapped).norm();
    EXPECT_LT(error_with, 1e-4) << "robot " << i;  // the small sampled-data residual before the wrap
    EXPECT_GT(error_without, 1.0) << "robot " << i;
  }
}

TEST(ObserverController, StateJumpShiftsZByLTimesTheJumpOnceInitialised)
{
  const Design design = paperDesign();
  ObserverController controller(design, 0);
  const Vector jump = (Vector(4) << 2.0 * M_PI, 0.0, 0.3, -0.7).finished();
  controller.applyStateJump(jump);  // nothing to shift yet: the first step initialises z from y
  const Vector y = (Vector(3) << 0.1, 0.2, 0.3).finished();
  controller.step(y, 0.05);
  ObserverController reference(design, 0);
  reference.step(y, 0.05);
  EXPECT_NEAR(controller.observerState()(0), reference.observerState()(0), 1e-15);
  const Vector before = controller.observerState();
  controller.applyStateJump(jump);
  const Vector expected = before + design.observers[0].L * jump;
  EXPECT_NEAR(controller.observerState()(0), expected(0), 1e-12);
  EXPECT_GT(std::abs(controller.observerState()(0) - before(0)), 0.1);
}

TEST(Limits, SpeedAndAccelerationClamps)
{
  Limits limits;
  limits.max_linear_speed = 0.75;
  limits.max_angular_speed = 1.5;
  limits.max_linear_acceleration = 0.3;
  limits.max_angular_acceleration = 1.75;
  VelocityLimiter limiter(limits);
  bool saturated = false;
  VelocityCommand out = limiter.limit({5.0, -9.0}, 0.05, &saturated);
  EXPECT_TRUE(saturated);
  EXPECT_NEAR(out.linear, 0.3 * 0.05, 1e-12);
  EXPECT_NEAR(out.angular, -1.75 * 0.05, 1e-12);
  for (int k = 0; k < 200; ++k)
  {
    out = limiter.limit({5.0, -9.0}, 0.05);
  }
  EXPECT_DOUBLE_EQ(out.linear, 0.75);
  EXPECT_DOUBLE_EQ(out.angular, -1.5);
  out = limiter.limit({0.74, -1.45}, 0.05, &saturated);
  EXPECT_FALSE(saturated);
  EXPECT_DOUBLE_EQ(out.linear, 0.74);
  limiter.reset({2.0, 0.0});  // e.g. odometry above the limit at a restart
  out = limiter.limit({2.0, 0.0}, 0.05);
  EXPECT_DOUBLE_EQ(out.linear, 0.75);
}

TEST(Limits, ObserverIntegratesTheAppliedInputNotTheDemand)
{
  Design design = paperDesign();
  design.limits.max_angular_speed = 0.01;
  design.limits.max_linear_speed = 2.05;
  ObserverController controller(design, 0);
  controller.resetApplied({2.0, 0.0});
  const Vector s = (Vector(4) << 0.3, -0.2, 0.5, -0.4).finished();
  const Vector y = measurement(design, 0, s);
  const ControllerStep step = controller.step(y, 0.05);
  EXPECT_TRUE(step.saturated);
  EXPECT_LE(std::abs(step.applied.angular), 0.01);
  EXPECT_LE(std::abs(step.applied.linear), 2.05);
  EXPECT_GT(std::abs(step.demand.angular), 0.01);
  ZohDiscretisation zoh;
  zoh.compute(design.observers[0].E, 0.05);
  const ObserverGains& g = design.observers[0];
  const Eigen::Vector2d u_applied(step.applied.linear - 2.0, step.applied.angular);
  const Vector expected = zoh.Ad * Vector::Constant(1, s(3)) + zoh.Gamma * (g.L * design.B[0] * u_applied + g.G * y);
  EXPECT_NEAR(controller.observerState()(0), expected(0), 1e-12);
}

TEST(ObserverController, ResetReinitialisesFromTheNextMeasurement)
{
  const Design design = paperDesign();
  ObserverController controller(design, 1);
  EXPECT_FALSE(controller.initialized());
  const Vector y = (Vector(3) << 0.1, 0.2, 0.3).finished();
  controller.step(y, 0.05);
  EXPECT_TRUE(controller.initialized());
  controller.reset();
  controller.resetApplied({0.0, 0.0});
  EXPECT_FALSE(controller.initialized());
  const Vector y2 = (Vector(3) << -0.4, 1.0, 2.0).finished();
  ObserverController fresh(design, 1);
  controller.step(y2, 0.05);
  fresh.step(y2, 0.05);
  EXPECT_NEAR(controller.observerState()(0), fresh.observerState()(0), 1e-15);
  EXPECT_THROW(ObserverController(design, 2), std::invalid_argument);
}

TEST(ObserverController, ARetimedStepEqualsOneExactStepOverTheTrueInterval)
{
  // A broadcast lost (the hold was longer than predicted) and a shorter hold: retimeLastStep(elapsed) after a step
  // predicted over dt gives the z of a step over `elapsed`, to round-off; the next command is the same too.
  const Design design = paperDesign();
  const Vector s = (Vector(4) << 0.01, -0.02, 0.03, -0.01).finished();  // small: no clamp is active
  const Vector y = measurement(design, 0, s);
  for (const auto& [predicted, elapsed] : {std::pair<double, double>{0.05, 0.2}, {0.2, 0.05}, {0.05, 0.05}})
  {
    ObserverController retimed(design, 0), reference(design, 0);
    retimed.resetApplied({design.nominal_speed, 0.0});
    reference.resetApplied({design.nominal_speed, 0.0});
    const ControllerStep a = retimed.step(y, predicted);
    const ControllerStep b = reference.step(y, elapsed);
    ASSERT_FALSE(a.saturated);
    ASSERT_FALSE(b.saturated);
    retimed.retimeLastStep(elapsed);
    EXPECT_NEAR((retimed.observerState() - reference.observerState()).norm(), 0.0, 1e-12)
        << "predicted " << predicted << " s, held " << elapsed << " s";
    const Vector y2 = measurement(design, 0, (Vector(4) << 0.02, -0.01, 0.01, 0.0).finished());
    EXPECT_NEAR(retimed.step(y2, elapsed).applied.angular, reference.step(y2, elapsed).applied.angular, 1e-12);
  }
  // Without a retime the observer is off by the missing interval's integration: the test above can fail.
  ObserverController unretimed(design, 0), reference(design, 0);
  unretimed.step(y, 0.05);
  reference.step(y, 0.2);
  EXPECT_GT((unretimed.observerState() - reference.observerState()).norm(), 1e-4);
}

TEST(ObserverController, ARetimeIntegratesTheAppliedInputAndOnlyOncePerStep)
{
  const Design design = paperDesign();
  const Vector s = (Vector(4) << 0.01, -0.02, 0.03, -0.01).finished();
  const Vector y = measurement(design, 0, s);
  ObserverController controller(design, 0);
  controller.retimeLastStep(0.2);  // before the first step: nothing to retime
  EXPECT_FALSE(controller.initialized());
  controller.resetApplied({design.nominal_speed, 0.0});
  controller.step(y, 0.05);
  const Vector z0 = Vector::Constant(1, s(3));  // L pinv(C) y for this design (OneDiscreteStepMatches...)
  const VelocityCommand applied{design.nominal_speed - 0.05, 0.02};  // what a safety layer sent instead
  controller.correctApplied(applied);
  controller.retimeLastStep(0.15);
  const Vector once = controller.observerState();
  controller.retimeLastStep(0.15);  // a second call for the same step is ignored
  EXPECT_EQ((controller.observerState() - once).norm(), 0.0);
  ZohDiscretisation zoh;
  zoh.compute(design.observers[0].E, 0.15);
  const ObserverGains& g = design.observers[0];
  const Eigen::Vector2d u(applied.linear - design.nominal_speed, applied.angular);
  const Vector expected = zoh.Ad * z0 + zoh.Gamma * (g.L * design.B[0] * u + g.G * y);
  EXPECT_NEAR((once - expected).norm(), 0.0, 1e-12);
  controller.reset();
  controller.retimeLastStep(0.3);  // after a reset: ignored, the next step initialises
  EXPECT_FALSE(controller.initialized());
}

}  // namespace
}  // namespace formation_control
