// Benchmark (prints, never fails): controller step cost per robot for N = 2, 5, 10, 20, 50 robots, with a
// generated chain design of the construction in docs/observer_design.md (n = 3N - 1, r = 2N, observers
// of order 2, the most the construction needs), plus the broadcaster's evaluation and the centralised law.
#include "formation_control/design.h"
#include "formation_control/observer_controller.h"
#include "formation_control/platoon_functions.h"

#include <chrono>
#include <cstdio>
#include <random>

namespace
{
using formation_control::Design;
using formation_control::Matrix;
using formation_control::Vector;

Design chainDesign(int robot_count, std::mt19937* rng)
{
  const double a = 0.25, beta = 0.12;
  const int k = 2 * robot_count - 1, n = robot_count + k, r = 1 + k;
  Design design;
  design.nominal_speed = a;
  design.limits.max_linear_speed = 0.75;
  design.limits.max_angular_speed = 1.5;
  for (int i = 0; i < robot_count; ++i)
  {
    design.robots.push_back("robot" + std::to_string(i + 1));
  }
  Matrix d = Matrix::Zero(robot_count - 1, robot_count);
  for (int e = 0; e + 1 < robot_count; ++e)
  {
    d(e, e) = 1.0;
    d(e, e + 1) = -1.0;
  }
  Matrix h_eta(robot_count, robot_count);
  h_eta << d, Matrix::Ones(1, robot_count);
  design.platoon_functions.H = Matrix::Zero(k, 3 * robot_count);
  design.platoon_functions.H.block(0, 0, robot_count - 1, robot_count) = d;
  design.platoon_functions.H.block(robot_count - 1, robot_count, robot_count, robot_count) = h_eta;
  design.platoon_functions.H.block(robot_count - 1, 2 * robot_count, robot_count, robot_count) = beta * h_eta;
  design.shapes.push_back({"line", Matrix::Zero(robot_count, 2)});
  design.A = Matrix::Zero(n, n);
  design.A.block(2 * robot_count - 1, 0, robot_count, robot_count) = a * h_eta;
  std::normal_distribution<double> normal(0.0, 0.3);
  auto random = [&](int rows, int cols) {
    return Matrix(Matrix::NullaryExpr(rows, cols, [&]() { return normal(*rng); }));
  };
  design.F = random(2 * robot_count, n);
  for (int i = 0; i < robot_count; ++i)
  {
    Matrix b = Matrix::Zero(n, 2);
    b(i, 1) = 1.0;
    if (i + 1 < robot_count)
    {
      b(robot_count + i, 0) = 1.0;
    }
    if (i > 0)
    {
      b(robot_count + i - 1, 0) = -1.0;
    }
    b.block(2 * robot_count - 1, 1, robot_count, 1) = beta * h_eta.col(i);
    design.B.push_back(b);
    Matrix c = Matrix::Zero(r, n);
    c(0, i) = 1.0;
    c.block(1, robot_count, k, k).setIdentity();
    design.C.push_back(c);
    formation_control::ObserverGains g;
    g.order = 2;
    g.E = -(a / beta) * Matrix::Identity(2, 2);
    g.L = random(2, n);
    g.G = random(2, r);
    g.K = random(2, 2);
    g.W = random(2, r);
    design.observers.push_back(g);
  }
  return design;
}

template <class F>
double microsecondsPerCall(F&& f, int calls)
{
  const auto start = std::chrono::steady_clock::now();
  for (int c = 0; c < calls; ++c)
  {
    f();
  }
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::micro>(stop - start).count() / calls;
}
}  // namespace

int main()
{
  std::mt19937 rng(7);
  std::printf("# formation_control step cost (Release, one core, steady_clock, mean over many calls)\n");
  std::printf("%4s %4s %4s  %22s  %22s  %24s  %22s\n", "N", "n", "r", "observer step [us/robot]",
              "all N observers [us]", "broadcast eval (all) [us]", "centralised u=FS [us]");
  for (int robot_count : {2, 5, 10, 20, 50})
  {
    const Design design = chainDesign(robot_count, &rng);
    std::vector<formation_control::ObserverController> controllers;
    for (int i = 0; i < robot_count; ++i)
    {
      controllers.emplace_back(design, i);
    }
    Vector y = Vector::Random(design.measurementCount()) * 0.01;
    const int calls = 200000 / robot_count;
    double sink = 0.0;
    const double observer_us = microsecondsPerCall(
        [&]() {
          for (auto& c : controllers)
          {
            sink += c.step(y, 0.05).applied.linear;
          }
        },
        calls);
    std::vector<formation_control::Pose2D> poses;
    for (int i = 0; i < robot_count; ++i)
    {
      poses.push_back({0.01 * i, 1.0 * i, 0.02});
    }
    const double eval_us = microsecondsPerCall(
        [&]() {
          sink += formation_control::evaluatePlatoon(design.H(), design.shapeOffsets("line"),
                                                     formation_control::PathSegment{0.3, 0.0, 0.0}, poses)
                      .h(0);
        },
        calls);
    formation_control::CentralizedController central(design);
    const Vector s = Vector::Random(design.stateCount()) * 0.01;
    const double central_us = microsecondsPerCall([&]() { sink += central.step(s, 0.05)[0].applied.linear; }, calls);
    std::printf("%4d %4d %4d  %22.3f  %22.3f  %24.3f  %22.3f\n", robot_count, design.stateCount(),
                design.measurementCount(), observer_us / robot_count, observer_us, eval_us, central_us);
    if (sink == 12345.678)
    {
      std::printf("(unlikely)\n");
    }
  }
  return 0;
}
