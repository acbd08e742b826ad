#include <formation_design/number_format.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

using formation_design::formatNumber;
using formation_design::parseNumber;

TEST(NumberFormat, ShortestTextWithAMantissaDot)
{
  EXPECT_EQ(formatNumber(3.0), "3.0");
  EXPECT_EQ(formatNumber(-0.25), "-0.25");
  EXPECT_EQ(formatNumber(1e-05), "1.0e-05");
  EXPECT_EQ(formatNumber(0.1), "0.1");
  EXPECT_EQ(formatNumber(0.0), "0.0");
  EXPECT_EQ(formatNumber(-0.0), "0.0");
  EXPECT_EQ(formatNumber(1.5e300), "1.5e+300");
  EXPECT_EQ(formatNumber(std::nan("")), ".nan");
  EXPECT_EQ(formatNumber(-INFINITY), "-.inf");
}

TEST(NumberFormat, EveryDoubleReadsBackExactly)
{
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<uint64_t> bits;
  int checked = 0;
  for (int i = 0; i < 200000; ++i)
  {
    const uint64_t b = bits(rng);
    double v;
    std::memcpy(&v, &b, sizeof v);
    if (!std::isfinite(v) || v == 0.0)
    {
      continue;
    }
    const auto back = parseNumber(formatNumber(v));
    ASSERT_TRUE(back.has_value()) << formatNumber(v);
    ASSERT_EQ(std::memcmp(&*back, &v, sizeof v), 0) << formatNumber(v);
    ++checked;
  }
  EXPECT_GT(checked, 190000);
}

TEST(NumberFormat, ParsesYamlNumbersOnly)
{
  EXPECT_EQ(parseNumber("+2"), 2.0);
  EXPECT_EQ(parseNumber(".5"), 0.5);
  EXPECT_EQ(parseNumber("-1.0e-3"), -1e-3);
  EXPECT_EQ(parseNumber("7"), 7.0);
  for (const char* bad : {"", "+", "++1", ".nan", ".inf", "-.Inf", "inf", "nan", "abc", "1.5x", "1,5", " 1"})
  {
    EXPECT_FALSE(parseNumber(bad).has_value()) << "'" << bad << "'";
  }
  EXPECT_TRUE(formation_design::isNonFiniteSpelling("-.Inf"));
  EXPECT_FALSE(formation_design::isNonFiniteSpelling("1.0"));
}
