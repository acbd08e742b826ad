#include "amigobot_sim/pacer.h"

#include <algorithm>
#include <chrono>
#include <utility>

namespace amigobot_sim
{
Pacer::Pacer(StepLock& lock, double step_s, double rate_factor, Hooks hooks)
  : lock_(lock), step_s_(step_s), rate_factor_(rate_factor), hooks_(std::move(hooks))
{}

Pacer::Pacer(StepLock& lock, double step_s, double rate_factor, Hooks hooks, SyncHooks sync)
  : lock_(lock)
  , step_s_(step_s)
  , rate_factor_(rate_factor)
  , hooks_(std::move(hooks))
  , sync_mode_(true)
  , sync_(std::move(sync))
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
  answered_.notify_all();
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
  if (sync_mode_)
  {
    runSync();
  }
  else if (rate_factor_ <= 0.0)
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

namespace amigobot_sim
{
void Pacer::runSync()
{
  using Clock = std::chrono::steady_clock;
  const Clock::time_point wall_anchor = Clock::now();
  std::unique_lock<std::mutex> guard(lock_.mutex());
  const double sim_anchor = hooks_.sim_time();
  const auto poll = std::chrono::milliseconds(100);  // keep_running() is looked at this often while waiting
  while (running_ && hooks_.keep_running())
  {
    std::string missing;
    const Clock::time_point deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(sync_.timeout));
    while (!sync_.period_answered(&missing))
    {
      if (!running_ || !hooks_.keep_running())
      {
        return;
      }
      const Clock::time_point now = Clock::now();
      if (now >= deadline)
      {
        guard.unlock();
        sync_.on_timeout(missing);
        running_ = false;
        return;
      }
      answered_.wait_until(guard, std::min(deadline, now + poll));
    }
    if (rate_factor_ > 0.0)
    {
      // The cap only delays a period; what is computed never depends on the wall clock.
      const double next = hooks_.sim_time() + sync_.period;
      const auto due = wall_anchor + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>((next - sim_anchor) / rate_factor_));
      guard.unlock();
      std::this_thread::sleep_until(due);
      guard.lock();
    }
    sync_.step_period();
  }
}

}  // namespace amigobot_sim
