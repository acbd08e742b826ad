// amigobot_driver_benchmark: prints parser throughput, command-to-robot latency over a pty, and the driver
// core's CPU use at the 10 Hz SIP rate (the emulator runs in a forked child so it is not counted).
// No ROS; never fails on timing.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "amigobot_driver/emulator.h"
#include "amigobot_driver/robot_client.h"
#include "bench_util.h"

using namespace amigobot_driver;

namespace
{
double cpuSeconds()
{
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

template <typename Pred>
bool waitUntil(Pred pred, double timeout_s)
{
  const double end = monotonicSeconds() + timeout_s;
  while (!pred() && monotonicSeconds() < end)
  {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return pred();
}

void parserThroughput()
{
  SipData sip;
  sip.sonar_count = 4;
  sip.has_battery_x10 = sip.has_charge_state = sip.has_rot_vel = sip.has_fault_flags = true;
  Bytes stream;
  const int packets = 200000;
  for (int i = 0; i < packets; ++i)
  {
    sip.x = static_cast<uint16_t>(i & 0x7FFF);
    const Bytes p = encodeSip(sip);
    stream.insert(stream.end(), p.begin(), p.end());
  }
  for (bool decode : {false, true})
  {
    PacketParser parser;
    uint64_t sum = 0;
    SipData out;
    std::string error;
    const auto start = std::chrono::steady_clock::now();
    for (size_t i = 0; i < stream.size(); i += 512)
    {
      parser.feed(stream.data() + i, std::min<size_t>(512, stream.size() - i), 0.0, [&](const protocol::PacketView& p) {
        sum += p.size;
        if (decode && decodeSip(p, &out, &error))
        {
          sum += out.x;
        }
      });
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("parser%-38s %.1f MB/s, %.2f M packets/s (%zu-byte SIPs, %llu delivered)\n",
                decode ? " + SIP decode" : " (framing + checksum)", stream.size() / s / 1e6, packets / s / 1e6,
                stream.size() / packets, static_cast<unsigned long long>(parser.stats().packets));
    (void)sum;
  }
}

void commandLatency()
{
  const std::string path = "/tmp/amigobot_bench_" + std::to_string(::getpid());
  RobotEmulator emulator(EmulatorOptions{});
  emulator.startPty(path);
  ClientOptions o;
  o.port = path;
  RobotClient client(o, ClientCallbacks{});
  client.start();
  if (!waitUntil([&] { return client.status().state == LinkState::CONNECTED; }, 5.0))
  {
    std::printf("command latency: could not connect: %s\n", client.status().last_error.c_str());
    return;
  }
  std::vector<double> samples;
  for (int i = 1; i <= 300; ++i)
  {
    emulator.clearCommands();
    const double sent = monotonicSeconds();
    client.command(0.001 * (i % 400 + 1), 0.0);
    const int expected = i % 400 + 1;
    double received = 0.0;
    waitUntil(
        [&] {
          for (const auto& c : emulator.commands())
          {
            if (c.command == protocol::VEL && c.value == expected)
            {
              received = c.time_s;
              return true;
            }
          }
          return false;
        },
        0.5);
    if (received > 0.0)
    {
      samples.push_back(received - sent);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  client.stop();
  bench::printLatency("command() -> VEL parsed by the robot (pty)", samples);
}

void cpuAtSipRate(double seconds)
{
  const std::string path = "/tmp/amigobot_bench_cpu_" + std::to_string(::getpid());
  const pid_t child = ::fork();
  if (child == 0)
  {
    RobotEmulator emulator(EmulatorOptions{});
    emulator.startPty(path);
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds + 5.0));
    emulator.stop();
    ::_exit(0);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::atomic<int> sips{0};
  ClientCallbacks cb;
  cb.on_sip = [&sips](const SipData&, const OdometryIntegrator&, double) { ++sips; };
  ClientOptions o;
  o.port = path;
  RobotClient client(o, cb);
  client.start();
  if (!waitUntil([&] { return client.status().state == LinkState::CONNECTED; }, 5.0))
  {
    std::printf("cpu: could not connect\n");
  }
  else
  {
    sips = 0;
    const double cpu0 = cpuSeconds();
    const double t0 = monotonicSeconds();
    while (monotonicSeconds() - t0 < seconds)
    {
      client.command(0.2, 0.1);  // a 10 Hz cmd_vel stream, as a controller would send
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    const double wall = monotonicSeconds() - t0;
    const double cpu = cpuSeconds() - cpu0;
    std::printf(
        "driver core CPU at the SIP rate               %.2f %% of one core (%.1f SIPs/s, 10 Hz commands, "
        "%.0f s)\n",
        100.0 * cpu / wall, sips / wall, wall);
  }
  client.stop();
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  ::unlink(path.c_str());
}
}  // namespace

int main()
{
  std::printf("amigobot_driver benchmark (numbers only; nothing here fails on timing)\n");
  parserThroughput();
  commandLatency();
  cpuAtSipRate(10.0);
  return 0;
}
