// The protocol's command resolution with remainder carrying: what is sent is whole units, its mean is what was
// asked, and stops, reversals and limits are exact.
#include "formation_design/command_resolution.h"

#include <gtest/gtest.h>

#include <cmath>

using formation_design::CommandQuantizer;
using formation_design::CommandResolution;
using formation_design::RemainderCarry;

namespace
{
constexpr double DEG = M_PI / 180.0;
}

TEST(RemainderCarry, WithoutCarryingASmallCorrectionIsAlwaysZero)
{
  RemainderCarry rounding(false);
  for (int k = 0; k < 100; ++k)
  {
    EXPECT_EQ(rounding.next(0.3, 100), 0);
  }
  EXPECT_EQ(rounding.next(0.6, 100), 1);
}

TEST(RemainderCarry, CarryingSendsTheMeanAsked)
{
  RemainderCarry carry(true);
  // 0.3 deg/s asked for 100 cycles: 30 ones and 70 zeros, in the order error feedback gives.
  long sum = 0;
  for (int k = 0; k < 100; ++k)
  {
    const long sent = carry.next(0.3, 100);
    EXPECT_TRUE(sent == 0 || sent == 1);
    sum += sent;
    EXPECT_LE(std::abs(carry.carried()), 0.5 + 1e-12);
  }
  EXPECT_EQ(sum, 30);
}

TEST(RemainderCarry, RunningSumStaysWithinHalfAUnitOfTheSumAsked)
{
  RemainderCarry carry(true);
  double asked = 0.0;
  long sent = 0;
  for (int k = 0; k < 1000; ++k)
  {
    const double value = 2.0 + 1.7 * std::sin(0.05 * k);  // positive throughout: no reset
    asked += value;
    sent += carry.next(value, 100);
    EXPECT_LE(std::abs(asked - static_cast<double>(sent)), 0.5 + 1e-9) << "cycle " << k;
  }
}

TEST(RemainderCarry, StopIsExactAndClearsTheCarry)
{
  RemainderCarry carry(true);
  EXPECT_EQ(carry.next(0.4, 100), 0);
  EXPECT_DOUBLE_EQ(carry.carried(), 0.4);
  EXPECT_EQ(carry.next(0.0, 100), 0);
  EXPECT_DOUBLE_EQ(carry.carried(), 0.0);
  EXPECT_EQ(carry.next(0.4, 100), 0);  // starts afresh: 0.4 alone rounds to 0
  EXPECT_EQ(carry.next(NAN, 100), 0);
  EXPECT_DOUBLE_EQ(carry.carried(), 0.0);
}

TEST(RemainderCarry, ReversalStartsAfresh)
{
  RemainderCarry carry(true);
  EXPECT_EQ(carry.next(0.4, 100), 0);   // carries 0.4
  EXPECT_EQ(carry.next(-0.4, 100), 0);  // not -0.4 + 0.4 = 0 by luck: the carry was dropped, -0.4 rounds to 0
  EXPECT_DOUBLE_EQ(carry.carried(), -0.4);
  EXPECT_EQ(carry.next(-0.4, 100), -1);  // -0.8
  EXPECT_NEAR(carry.carried(), 0.2, 1e-12);
}

TEST(RemainderCarry, NeverBeyondTheLimitAndNoCarryFromSaturation)
{
  RemainderCarry carry(true);
  EXPECT_EQ(carry.next(99.7, 100), 100);
  EXPECT_NEAR(carry.carried(), -0.3, 1e-12);
  EXPECT_EQ(carry.next(150.0, 100), 100);
  EXPECT_DOUBLE_EQ(carry.carried(), 0.0);
  EXPECT_EQ(carry.next(-150.0, 100), -100);
  EXPECT_EQ(carry.next(5.0, 0), 0);
}

TEST(CommandQuantizer, SendsWholeMillimetresAndDegreesInSi)
{
  CommandQuantizer q;
  const auto c = q.next(0.1234, 10.4 * DEG, 1.0, 300.0 * DEG);
  EXPECT_EQ(c.linear_units, 123);
  EXPECT_EQ(c.angular_units, 10);
  EXPECT_DOUBLE_EQ(c.linear, 0.123);
  EXPECT_DOUBLE_EQ(c.angular, 10.0 * DEG);
  const auto d = q.next(0.1234, 10.4 * DEG, 1.0, 300.0 * DEG);  // carried: 0.4 mm/s + 0.4 = 0.8 -> 124 ...
  EXPECT_EQ(d.linear_units, 124);
  EXPECT_EQ(d.angular_units, 11);
}

TEST(CommandQuantizer, LimitsAreWholeUnitsBelowTheSiLimit)
{
  CommandQuantizer q;
  // 0.5 rad/s = 28.65 deg/s: RVEL may carry at most 28.
  const auto c = q.next(0.0, 1.0, 1.0, 0.5);
  EXPECT_EQ(c.angular_units, 28);
  EXPECT_LE(c.angular, 0.5);
  const auto nan = q.next(NAN, 0.1, 1.0, 0.5);
  EXPECT_EQ(nan.linear_units, 0);
  EXPECT_EQ(nan.angular_units, 0);
}

TEST(CommandQuantizer, WithoutCarryingItIsPlainRounding)
{
  CommandResolution resolution;
  resolution.carry = false;
  CommandQuantizer q(resolution);
  for (int k = 0; k < 10; ++k)
  {
    const auto c = q.next(0.0004, 0.4 * DEG, 1.0, 5.0);
    EXPECT_EQ(c.linear_units, 0);
    EXPECT_EQ(c.angular_units, 0);
  }
}
