// The pacing thread: advances the simulation at rate_factor x real time (re-anchoring when more than 0.5 s wall
// behind instead of racing to catch up) or as fast as possible (rate_factor 0), stepping aside for callbacks that
// wait for the step lock. ROS-free: the shell gives it the step and the lock.
#ifndef AMIGOBOT_SIM_PACER_H
#define AMIGOBOT_SIM_PACER_H

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace amigobot_sim
{
/// The lock between the pacing thread and callbacks. std::mutex is not fair: callbacks announce themselves
/// (CallbackLock) and the flat-out loop yields to them.
class StepLock
{
public:
  std::mutex& mutex() { return mutex_; }
  bool callbacksWaiting() const { return waiters_.load() > 0; }

  /// Held by a callback (service, command) for its scope.
  class CallbackLock
  {
  public:
    explicit CallbackLock(StepLock& owner) : owner_(owner)
    {
      ++owner_.waiters_;
      owner_.mutex_.lock();
      --owner_.waiters_;
    }
    ~CallbackLock() { owner_.mutex_.unlock(); }
    CallbackLock(const CallbackLock&) = delete;
    CallbackLock& operator=(const CallbackLock&) = delete;

  private:
    StepLock& owner_;
  };

private:
  std::mutex mutex_;
  std::atomic<int> waiters_{0};
};

class Pacer
{
public:
  struct Hooks
  {
    std::function<double()> sim_time;    ///< [s], called with the lock held
    std::function<void()> step;          ///< one physics step and its messages, called with the lock held
    std::function<bool()> keep_running;  ///< e.g. ros::ok(); checked every iteration
    /// Runs first in the thread, without the lock (the start-paused wait); false: end the thread without pacing.
    std::function<bool()> before_start;
  };

  /// Sync mode (docs/simulator.md): a period is stepped only when every node has answered the one before.
  struct SyncHooks
  {
    /// True when the answers for the period just published are all in; else `missing` says what is awaited.
    /// Called with the lock held.
    std::function<bool(std::string* missing)> period_answered;
    /// Steps one period, publishes its messages and the simulator's own answer; called with the lock held.
    std::function<void()> step_period;
    /// The answers did not come within `timeout` [s] of wall time; called once, without the lock, then the
    /// thread ends.
    std::function<void(const std::string& missing)> on_timeout;
    double period = 0.05;   ///< [s] of simulated time
    double timeout = 10.0;  ///< [s] wall
  };

  /// step_s: physics step [s]; rate_factor: 1 real time, k faster, 0 as fast as possible.
  Pacer(StepLock& lock, double step_s, double rate_factor, Hooks hooks);
  /// Sync mode; rate_factor > 0 caps it at rate_factor x real time.
  Pacer(StepLock& lock, double step_s, double rate_factor, Hooks hooks, SyncHooks sync);
  ~Pacer();
  Pacer(const Pacer&) = delete;
  Pacer& operator=(const Pacer&) = delete;

  void start();
  /// Stops and joins the thread (also during before_start, which must watch running()).
  void stop();
  bool running() const { return running_.load(); }
  /// Sync mode: an answer or a command arrived (call after releasing the lock); the thread looks again.
  void notify() { answered_.notify_one(); }

private:
  void run();
  void runFlatOut();
  void runPaced();
  void runSync();

  StepLock& lock_;
  double step_s_;
  double rate_factor_;
  Hooks hooks_;
  bool sync_mode_{false};
  SyncHooks sync_;
  std::condition_variable answered_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_PACER_H
