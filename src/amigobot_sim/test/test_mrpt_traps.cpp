// The four MRPT 2.5.8 traps of docs/simulator.md ("MRPT traps avoided"): each test first shows the trap on MRPT itself
// (so the test notices if a future MRPT fixes it), then checks that our component does not fall into it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <mrpt/kinematics/CVehicleSimul_DiffDriven.h>
#include <mrpt/obs/CObservationRange.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>

#include "amigobot_sim/simulator.h"
#include "amigobot_sim/sonar.h"
#include "amigobot_sim/world.h"

using namespace amigobot_sim;

TEST(MrptTraps, ExtraHalfMillisecondSubStepPerCall)
{
  mrpt::kinematics::CVehicleSimul_DiffDriven mrpt_sim;
  mrpt_sim.movementCommand(1.0, 0.0);
  for (int k = 0; k < 100; ++k)
  {
    mrpt_sim.simulateOneTimeStep(0.01);
  }
  EXPECT_GT(mrpt_sim.getTime(), 1.04);  // the trap: 100 x 10 ms is not 1 s there
  EXPECT_GT(mrpt_sim.getCurrentGTPose().x, 1.04);

  SimulatorConfig config;
  config.odometry_noise.enabled = false;
  config.limits.max_linear_acceleration = 1e9;
  Simulator sim(config, {{"a", {}}});
  for (int k = 0; k < 100; ++k)
  {
    sim.setCommand(0, 1.0, 0.0);
    sim.step();
  }
  EXPECT_DOUBLE_EQ(sim.time(), 1.0);
  EXPECT_NEAR(sim.state(0).ground_truth.x, 1.0, 1e-8);  // the 1e9 m/s^2 ramp costs 5e-10 m
}

TEST(MrptTraps, OdometryNoiseDriftsAStillRobot)
{
  mrpt::kinematics::CVehicleSimul_DiffDriven mrpt_sim;
  mrpt_sim.setOdometryErrors(true);  // MRPT's defaults
  mrpt_sim.movementCommand(0.0, 0.0);
  for (int k = 0; k < 100; ++k)
  {
    mrpt_sim.simulateOneTimeStep(0.01);
  }
  const auto gt = mrpt_sim.getCurrentGTPose();
  const auto odo = mrpt_sim.getCurrentOdometricPose();
  EXPECT_GT(std::max(std::hypot(gt.x, gt.y), std::hypot(odo.x, odo.y)), 0.1);  // the trap: metres, at rest

  SimulatorConfig config;  // our default: noise on
  ASSERT_TRUE(config.odometry_noise.enabled);
  Simulator sim(config, {{"a", {}}});
  sim.runUntil(10.0);
  EXPECT_EQ(sim.odometryPose(0).x, 0.0);
  EXPECT_EQ(sim.odometryPose(0).y, 0.0);
  EXPECT_EQ(sim.state(0).ground_truth.x, 0.0);
}

TEST(MrptTraps, RayTracerStopsAtEightyPercentOfMaxRange)
{
  // Wall face at 3.5 m, maximum range 4 m.
  const World world = World::fromShapes({{3.55, -5.0, 3.55, 5.0, 0.1}}, {}, 0.02, 1.0);
  float mrpt_range = 0.0f;
  bool mrpt_valid = true;
  world.grid()->simulateScanRay(0.0, 0.0, 0.0, mrpt_range, mrpt_valid, 4.0);
  EXPECT_FALSE(mrpt_valid && std::abs(mrpt_range - 3.5f) < 0.05f);  // the trap: no valid 3.5 m hit

  EXPECT_NEAR(world.castRay(0.0, 0.0, 0.0, 4.0), 3.5, 1e-5);
  SonarConfig sonar;
  sonar.max_range = 4.0;
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 0.0}, sonar), 3.5, 1e-5);
}

TEST(MrptTraps, SonarSimulatorMissesWhenTheFirstRayMisses)
{
  // A half wall: only the counter-clockwise half of the cone (angles > 0) meets it, at 2 m.
  const World world = World::fromShapes({}, {{2.05, 1.0, 0.1, 2.0, 0.0}}, 0.02, 3.0);
  mrpt::obs::CObservationRange obs;
  obs.minSensorDistance = 0.0f;
  obs.maxSensorDistance = 5.0f;
  obs.sensorConeApperture = static_cast<float>(30.0 * M_PI / 180.0);
  mrpt::obs::CObservationRange::TMeasurement m;
  m.sensorID = 0;
  m.sensorPose = mrpt::math::TPose3D(0, 0, 0, 0, 0, 0);
  m.sensedDistance = 0.0f;
  obs.sensedData.push_back(m);
  world.grid()->sonarSimulator(obs, mrpt::poses::CPose2D(0, 0, 0));
  EXPECT_LT(obs.sensedData.front().sensedDistance, 1.0f);  // the trap: "no echo" (0)

  SonarConfig sonar;
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 0.0}, sonar), 2.0, 1e-3);
}
