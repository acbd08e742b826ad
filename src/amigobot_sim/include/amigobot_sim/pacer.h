// The pacing thread: advances the simulation at rate_factor x real time (re-anchoring when more than 0.5 s wall
// behind instead of racing to catch up) or as fast as possible (rate_factor 0), stepping aside for callbacks that
// wait for the step lock. ROS-free: the shell gives it the step and the lock.
#ifndef AMIGOBOT_SIM_PACER_H
#define AMIGOBOT_SIM_PACER_H

#include <atomic>
#include <functional>
#include <mutex>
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

  /// step_s: physics step [s]; rate_factor: 1 real time, k faster, 0 as fast as possible.
  Pacer(StepLock& lock, double step_s, double rate_factor, Hooks hooks);
  ~Pacer();
  Pacer(const Pacer&) = delete;
  Pacer& operator=(const Pacer&) = delete;

  void start();
  /// Stops and joins the thread (also during before_start, which must watch running()).
  void stop();
  bool running() const { return running_.load(); }

private:
  void run();
  void runFlatOut();
  void runPaced();

  StepLock& lock_;
  double step_s_;
  double rate_factor_;
  Hooks hooks_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_PACER_H
