// The link model without ROS: delay and jitter statistics, Bernoulli loss, outages, reordering, determinism of the
// seed, parameter rules. The statistical bounds are several standard errors wide and the seeds fixed, so each test
// is deterministic and fails when the model is off by more than the bound.
#include "formation_control/link_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace formation_control
{
namespace
{
constexpr int kMessages = 10000;
constexpr double kInterval = 0.05;  // [s] between sends: the broadcast's 20 Hz

struct Sample
{
  double send = 0.0;
  LinkFate fate;
};

std::vector<Sample> run(const LinkParameters& parameters, int messages = kMessages, double first_send = 0.0,
                        double interval = kInterval)
{
  LinkModel link(parameters);
  std::vector<Sample> samples;
  for (int k = 0; k < messages; ++k)
  {
    const double send = first_send + k * interval;
    samples.push_back({send, link.offer(send)});
  }
  return samples;
}

/// The binomial bound: |fraction - p| within `sigmas` standard deviations of a fraction of n draws.
double binomialBound(double p, int n, double sigmas = 4.0)
{
  return sigmas * std::sqrt(p * (1.0 - p) / n);
}
}  // namespace

TEST(LinkModel, MeanDelayAndJitterAreTheConfiguredOnes)
{
  LinkParameters parameters;
  parameters.delay = 0.05;
  parameters.jitter = 0.02;
  parameters.seed = 7;
  double sum = 0.0, sum_squares = 0.0, smallest = std::numeric_limits<double>::infinity();
  int delivered = 0;
  for (const Sample& s : run(parameters))
  {
    ASSERT_TRUE(s.fate.delivered());
    const double delay = s.fate.delivery_time - s.send;
    sum += delay;
    sum_squares += delay * delay;
    smallest = std::min(smallest, delay);
    ++delivered;
  }
  const double mean = sum / delivered;
  const double deviation = std::sqrt(sum_squares / delivered - mean * mean);
  // Standard error of the mean: 0.02 / sqrt(10000) = 0.2 ms; the bound is 5 of them.
  EXPECT_NEAR(mean, 0.05, 1e-3);
  EXPECT_NEAR(deviation, 0.02, 1e-3);
  EXPECT_GE(smallest, 0.0);
}

TEST(LinkModel, TheJitterIsTruncatedAtZeroDelay)
{
  LinkParameters parameters;
  parameters.jitter = 0.02;  // no mean delay: half of the draws are negative, and become 0
  int zero = 0;
  for (const Sample& s : run(parameters))
  {
    const double delay = s.fate.delivery_time - s.send;
    ASSERT_GE(delay, 0.0);
    zero += delay == 0.0 ? 1 : 0;
  }
  EXPECT_NEAR(static_cast<double>(zero) / kMessages, 0.5, binomialBound(0.5, kMessages));
}

TEST(LinkModel, TheLossFractionIsWithinTheBinomialBound)
{
  for (const double loss : {0.1, 0.3})
  {
    LinkParameters parameters;
    parameters.loss = loss;
    parameters.delay = 0.05;
    parameters.seed = 3;
    int lost = 0;
    for (const Sample& s : run(parameters))
    {
      lost += s.fate.outcome == LinkFate::Outcome::LOST ? 1 : 0;
    }
    EXPECT_NEAR(static_cast<double>(lost) / kMessages, loss, binomialBound(loss, kMessages)) << "loss " << loss;
  }
  LinkParameters none, all;
  all.loss = 1.0;
  for (const Sample& s : run(none, 1000))
  {
    ASSERT_TRUE(s.fate.delivered());
    ASSERT_EQ(s.fate.delivery_time, s.send);  // no delay, no jitter: at once
  }
  for (const Sample& s : run(all, 1000))
  {
    ASSERT_EQ(s.fate.outcome, LinkFate::Outcome::LOST);
  }
}

TEST(LinkModel, AnOutageDropsEverythingInsideItAndNothingOutside)
{
  LinkParameters parameters;
  parameters.delay = 0.05;
  parameters.outages = {{10.0, 1.0}, {20.0, 0.5}};  // relative to the first message, sent at t = 100 s
  const std::vector<Sample> samples = run(parameters, 3000, 100.0, 0.01);
  LinkModel probe(parameters);
  int inside = 0;
  for (const Sample& s : samples)
  {
    const double since_first = s.send - 100.0;
    // Half-open [start, start + duration), with a margin for the rounding of the send times.
    const bool in_first = since_first > 10.0 - 1e-9 && since_first < 11.0 - 1e-9;
    const bool in_second = since_first > 20.0 - 1e-9 && since_first < 20.5 - 1e-9;
    if (in_first || in_second)
    {
      ++inside;
      EXPECT_EQ(s.fate.outcome, LinkFate::Outcome::OUTAGE) << "sent " << since_first << " s after the first";
    }
    else if (std::abs(since_first - 10.0) > 1e-6 && std::abs(since_first - 11.0) > 1e-6 &&
             std::abs(since_first - 20.0) > 1e-6 && std::abs(since_first - 20.5) > 1e-6)
    {
      EXPECT_TRUE(s.fate.delivered()) << "sent " << since_first << " s after the first";
    }
  }
  EXPECT_GE(inside, 149);  // 1.5 s of 10 ms sends
  // Absolute times: the same outage at [110, 111) s of the clock, whatever the first message.
  parameters.outages_absolute = true;
  parameters.outages = {{110.0, 1.0}};
  LinkModel absolute(parameters);
  EXPECT_TRUE(absolute.offer(105.0).delivered());
  EXPECT_EQ(absolute.offer(110.5).outcome, LinkFate::Outcome::OUTAGE);
  EXPECT_TRUE(absolute.offer(111.0).delivered());
  EXPECT_TRUE(absolute.inOutage(110.99));
  EXPECT_FALSE(probe.inOutage(110.5));  // relative: no origin before the first message
}

TEST(LinkModel, JitterAndTheExplicitReorderingLetMessagesOvertake)
{
  const auto overtaken = [](const std::vector<Sample>& samples) {
    int count = 0;
    double latest = -std::numeric_limits<double>::infinity();
    for (const Sample& s : samples)
    {
      count += s.fate.delivery_time < latest ? 1 : 0;  // arrives before one sent earlier
      latest = std::max(latest, s.fate.delivery_time);
    }
    return count;
  };
  LinkParameters steady;
  steady.delay = 0.05;
  EXPECT_EQ(overtaken(run(steady)), 0);
  LinkParameters jittery = steady;
  jittery.jitter = 0.02;
  // With 50 ms between sends, message k+1 overtakes k when their jitters differ by more than 50 ms: 2.5 sigma of
  // the difference (sigma 28 ms), 3.9 % of the messages.
  const int by_jitter = overtaken(run(jittery));
  EXPECT_NEAR(static_cast<double>(by_jitter) / kMessages, 0.039, 0.01);
  LinkParameters held = steady;
  held.reorder = 0.1;
  held.reorder_delay = 0.12;  // more than two intervals: the next two overtake a held-back one
  LinkModel link(held);
  int held_back = 0;
  std::vector<Sample> samples;
  for (int k = 0; k < kMessages; ++k)
  {
    samples.push_back({k * kInterval, link.offer(k * kInterval)});
    held_back += samples.back().fate.held_back ? 1 : 0;
  }
  EXPECT_NEAR(static_cast<double>(held_back) / kMessages, 0.1, binomialBound(0.1, kMessages));
  EXPECT_EQ(link.counters().held_back, static_cast<uint64_t>(held_back));
  EXPECT_GT(overtaken(samples), held_back);  // each held-back one is overtaken by the next (not held back) ones
}

TEST(LinkModel, TheSameSeedGivesTheSameSequenceAndAnotherSeedAnother)
{
  LinkParameters parameters;
  parameters.delay = 0.05;
  parameters.jitter = 0.02;
  parameters.loss = 0.1;
  parameters.reorder = 0.05;
  parameters.reorder_delay = 0.1;
  parameters.seed = 42;
  const std::vector<Sample> a = run(parameters, 2000), b = run(parameters, 2000);
  parameters.seed = 43;
  const std::vector<Sample> c = run(parameters, 2000);
  int differ = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
  {
    ASSERT_EQ(a[k].fate.outcome, b[k].fate.outcome) << k;
    ASSERT_EQ(a[k].fate.delivery_time, b[k].fate.delivery_time) << k;
    differ += a[k].fate.outcome != c[k].fate.outcome || a[k].fate.delivery_time != c[k].fate.delivery_time ? 1 : 0;
  }
  EXPECT_GT(differ, 1900);
}

TEST(LinkModel, AnOutageDoesNotShiftTheFateOfTheMessagesAfterIt)
{
  // The draws are made for every message: with or without an outage, message k after it has the same fate.
  LinkParameters parameters;
  parameters.delay = 0.05;
  parameters.jitter = 0.02;
  parameters.loss = 0.2;
  const std::vector<Sample> plain = run(parameters, 1000);
  parameters.outages = {{5.0, 2.0}};
  const std::vector<Sample> with_outage = run(parameters, 1000);
  for (std::size_t k = 0; k < plain.size(); ++k)
  {
    if (plain[k].send >= 7.0)
    {
      ASSERT_EQ(plain[k].fate.outcome, with_outage[k].fate.outcome) << k;
      ASSERT_EQ(plain[k].fate.delivery_time, with_outage[k].fate.delivery_time) << k;
    }
  }
}

TEST(LinkModel, BadParametersAreRefusedNamingEachRule)
{
  const auto problems = [](const LinkParameters& p) { return findLinkParameterProblems(p); };
  LinkParameters p;
  EXPECT_EQ(problems(p), "");
  p.delay = -0.01;
  p.jitter = std::numeric_limits<double>::quiet_NaN();
  p.loss = 1.5;
  p.reorder = -0.1;
  p.reorder_delay = std::numeric_limits<double>::infinity();
  p.outages = {{-1.0, 1.0}, {2.0, 0.0}};
  const std::string all = problems(p);
  for (const char* expected : {"delay = -0.01", "jitter = nan", "loss = 1.5 is invalid: must be a probability",
                               "reorder = -0.1", "reorder_delay = inf", "outages[0] start = -1",
                               "outages[1] duration = 0 is invalid: must be a finite number > 0"})
  {
    EXPECT_NE(all.find(expected), std::string::npos) << "missing '" << expected << "' in:\n" << all;
  }
  EXPECT_THROW(LinkModel{p}, LinkParameterError);
  try
  {
    LinkModel model(p);
  }
  catch (const LinkParameterError& e)
  {
    EXPECT_NE(std::string(e.what()).find("docs/link_emulator.md"), std::string::npos) << e.what();
  }
  // Absolute outages may start at any finite time, even before 0.
  LinkParameters absolute;
  absolute.outages_absolute = true;
  absolute.outages = {{-1.0, 1.0}};
  EXPECT_EQ(problems(absolute), "");
}

}  // namespace formation_control
