#include "amigobot_sim/pacer.h"

#include <chrono>
#include <utility>

namespace amigobot_sim
{
Pacer::Pacer(StepLock& lock, double step_s, double rate_factor, Hooks hooks)
  : lock_(lock), step_s_(step_s), rate_factor_(rate_factor), hooks_(std::move(hooks))
{}

Pacer::~Pacer()
{
  stop();
}

void Pacer::start()
{
  if (running_)
  {
    return;
  }
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void Pacer::stop()
{
  running_ = false;
  if (thread_.joinable())
  {
    thread_.join();
  }
}

void Pacer::run()
{
  if (hooks_.before_start && !hooks_.before_start())
  {
    return;
  }
  if (rate_factor_ <= 0.0)
  {
    runFlatOut();
  }
  else
  {
    runPaced();
  }
}

void Pacer::runFlatOut()
{
  while (running_ && hooks_.keep_running())
  {
    {
      std::lock_guard<std::mutex> guard(lock_.mutex());
      hooks_.step();
    }
    while (lock_.callbacksWaiting() && running_)
    {
      std::this_thread::yield();
    }
  }
}

void Pacer::runPaced()
{
  using Clock = std::chrono::steady_clock;
  Clock::time_point wall_anchor = Clock::now();
  double sim_anchor = 0.0;
  {
    std::lock_guard<std::mutex> guard(lock_.mutex());
    sim_anchor = hooks_.sim_time();
  }
  while (running_ && hooks_.keep_running())
  {
    const Clock::time_point now = Clock::now();
    const double target = sim_anchor + std::chrono::duration<double>(now - wall_anchor).count() * rate_factor_;
    std::unique_lock<std::mutex> guard(lock_.mutex());
    const double next = hooks_.sim_time() + step_s_;
    if (next <= target + 1e-12)
    {
      hooks_.step();
      guard.unlock();
      // More than 0.5 s (wall) behind: the machine cannot keep up; re-anchor instead of racing to catch up.
      if ((target - next) / rate_factor_ > 0.5)
      {
        wall_anchor = Clock::now();
        sim_anchor = next;
      }
      continue;
    }
    guard.unlock();
    const auto due = wall_anchor + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>((next - sim_anchor) / rate_factor_));
    std::this_thread::sleep_until(due);
  }
}

}  // namespace amigobot_sim
