// amigobot_emulator: an emulated AmigoBot on a pseudo-terminal or a TCP port (see --help).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>

#include "amigobot_driver/emulator.h"

namespace
{
volatile std::sig_atomic_t g_stop = 0;
void onSignal(int /*signal*/)
{
  g_stop = 1;
}

void usage()
{
  std::cout << "usage: amigobot_emulator (--pty PATH | --tcp PORT) [options]\n"
               "  --pty PATH          create a pseudo-terminal and symlink its slave at PATH (a serial robot)\n"
               "  --tcp PORT          listen on 127.0.0.1:PORT (MobileSim style; 0 = any free port)\n"
               "  --subtype S         amigo | amigo-sh (default amigo-sh); anything else tests refusal\n"
               "  --name NAME         robot name reported in SYNC2/CONFIG (default AmigoBotEmulator)\n"
               "  --room HALF_WIDTH   square room of walls at +-HALF_WIDTH m (sonar echoes); default none\n"
               "  --start X,Y,TH      true start pose in m, m, rad (default 0,0,0)\n"
               "  --raw-offset X,Y    initial firmware position counters in mm (e.g. near the 15-bit wrap)\n"
               "  --sip-cycle S       SIP period in s (default 0.1)\n"
               "  --watchdog S        firmware watchdog in s (default 2)\n"
               "  --report-state H:P  send the true state as a UDP datagram to IPv4 address H, port P every SIP\n"
               "                      cycle (format: docs/deployment.md; for stand-in fleets and their tests)\n"
               "Arguments of the form name:=value (roslaunch's __name, __log) are ignored.\n"
               "faults:\n"
               "  --never-answer      read everything, answer nothing\n"
               "  --start-open        behave as if an earlier client left the robot open\n"
               "  --corrupt-every K   corrupt the checksum of every K-th packet\n"
               "  --garbage-every K   send junk before every K-th packet\n"
               "  --truncate-every K  cut every K-th packet in half\n"
               "  --drop-after S      drop the link once after S seconds (for --drop-for S2, default 0.5)\n"
               "  --quiet             no log output\n";
}

bool parseNumbers(const std::string& text, double* values, int count)
{
  size_t pos = 0;
  for (int i = 0; i < count; ++i)
  {
    char* end = nullptr;
    values[i] = std::strtod(text.c_str() + pos, &end);
    const size_t used = static_cast<size_t>(end - (text.c_str() + pos));
    if (used == 0)
    {
      return false;
    }
    pos += used;
    if (i + 1 < count)
    {
      if (pos >= text.size() || text[pos] != ',')
      {
        return false;
      }
      ++pos;
    }
  }
  return pos == text.size();
}
// The true-state report's socket: an unconnected UDP socket and its destination.
struct StateReporter
{
  int socket_fd = -1;
  sockaddr_in destination{};

  StateReporter() = default;
  StateReporter(const StateReporter&) = delete;  // owns the socket
  StateReporter& operator=(const StateReporter&) = delete;
  StateReporter(StateReporter&&) = delete;
  StateReporter& operator=(StateReporter&&) = delete;

  bool open(const std::string& host_port)
  {
    const size_t colon = host_port.rfind(':');
    if (colon == std::string::npos)
    {
      return false;
    }
    const std::string host = host_port.substr(0, colon);
    char* end = nullptr;
    const long port = std::strtol(host_port.c_str() + colon + 1, &end, 10);
    if (*end != '\0' || port <= 0 || port > 65535)
    {
      return false;
    }
    destination.sin_family = AF_INET;
    destination.sin_port = htons(static_cast<uint16_t>(port));
    if (inet_pton(AF_INET, host.c_str(), &destination.sin_addr) != 1)
    {
      return false;
    }
    socket_fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    return socket_fd >= 0;
  }

  void send(const std::string& line) const
  {
    // Best effort, like the motion-capture stream it stands in for: a lost datagram is not an error.
    (void)::sendto(socket_fd, line.data(), line.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&destination),
                   sizeof(destination));
  }

  ~StateReporter()
  {
    if (socket_fd >= 0)
    {
      ::close(socket_fd);
    }
  }
};

double wallSeconds()
{
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
}  // namespace

int main(int argc, char** argv)
{
  using amigobot_driver::EmulatorOptions;
  EmulatorOptions options;
  std::string pty_path;
  std::string report_state;
  int tcp_port = -1;
  bool quiet = false;
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg.find(":=") != std::string::npos)
    {
      continue;  // started by roslaunch as a node
    }
    auto value = [&](double* out, int count) {
      if (i + 1 >= argc || !parseNumbers(argv[i + 1], out, count))
      {
        std::cerr << "amigobot_emulator: " << arg << " needs " << count << " comma-separated number(s)\n";
        std::exit(2);
      }
      ++i;
    };
    auto text = [&]() -> std::string {
      if (i + 1 >= argc)
      {
        std::cerr << "amigobot_emulator: " << arg << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    double v[3] = {0, 0, 0};
    if (arg == "--help" || arg == "-h")
    {
      usage();
      return 0;
    }
    else if (arg == "--pty")
    {
      pty_path = text();
    }
    else if (arg == "--tcp")
    {
      value(v, 1);
      tcp_port = static_cast<int>(v[0]);
    }
    else if (arg == "--subtype")
    {
      options.subtype = text();
    }
    else if (arg == "--name")
    {
      options.name = text();
    }
    else if (arg == "--room")
    {
      value(v, 1);
      options.walls = amigobot_driver::squareRoom(v[0]);
    }
    else if (arg == "--start")
    {
      value(v, 3);
      options.start_pose = {v[0], v[1], v[2]};
    }
    else if (arg == "--raw-offset")
    {
      value(v, 2);
      options.raw_offset_x_mm = v[0];
      options.raw_offset_y_mm = v[1];
    }
    else if (arg == "--sip-cycle")
    {
      value(v, 1);
      options.sip_cycle_s = v[0];
    }
    else if (arg == "--watchdog")
    {
      value(v, 1);
      options.watchdog_s = v[0];
    }
    else if (arg == "--never-answer")
    {
      options.faults.never_answer = true;
    }
    else if (arg == "--start-open")
    {
      options.faults.start_open = true;
    }
    else if (arg == "--corrupt-every")
    {
      value(v, 1);
      options.faults.corrupt_every = static_cast<int>(v[0]);
    }
    else if (arg == "--garbage-every")
    {
      value(v, 1);
      options.faults.garbage_every = static_cast<int>(v[0]);
    }
    else if (arg == "--truncate-every")
    {
      value(v, 1);
      options.faults.truncate_every = static_cast<int>(v[0]);
    }
    else if (arg == "--drop-after")
    {
      value(v, 1);
      options.faults.drop_link_after_s = v[0];
    }
    else if (arg == "--drop-for")
    {
      value(v, 1);
      options.faults.drop_duration_s = v[0];
    }
    else if (arg == "--report-state")
    {
      report_state = text();
    }
    else if (arg == "--quiet")
    {
      quiet = true;
    }
    else
    {
      std::cerr << "amigobot_emulator: unknown option " << arg << "\n";
      usage();
      return 2;
    }
  }
  if (pty_path.empty() == (tcp_port < 0))
  {
    std::cerr << "amigobot_emulator: give exactly one of --pty PATH or --tcp PORT\n";
    usage();
    return 2;
  }
  if (!(options.sip_cycle_s >= 0.01 && options.sip_cycle_s <= 1.0) || !(options.watchdog_s > 0.0))
  {
    std::cerr << "amigobot_emulator: --sip-cycle must be in [0.01, 1] s and --watchdog > 0\n";
    return 2;
  }
  StateReporter reporter;
  if (!report_state.empty() && !reporter.open(report_state))
  {
    std::cerr << "amigobot_emulator: --report-state needs IPV4_ADDRESS:PORT, got '" << report_state << "'\n";
    return 2;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  amigobot_driver::RobotEmulator emulator(options);
  if (!quiet)
  {
    emulator.setLogger([](const std::string& m) { std::cerr << "[amigobot_emulator] " << m << std::endl; });
  }
  try
  {
    if (!pty_path.empty())
    {
      emulator.startPty(pty_path);
      std::cerr << "[amigobot_emulator] " << options.subtype << " '" << options.name << "' on pty " << pty_path
                << std::endl;
    }
    else
    {
      emulator.startTcp(tcp_port);
      std::cerr << "[amigobot_emulator] " << options.subtype << " '" << options.name
                << "' on tcp 127.0.0.1:" << emulator.tcpPort() << std::endl;
    }
  }
  catch (const std::exception& e)
  {
    std::cerr << "amigobot_emulator: " << e.what() << "\n";
    return 1;
  }
  const auto report_period = std::chrono::duration<double>(options.sip_cycle_s);
  auto next_report = std::chrono::steady_clock::now();
  while (!g_stop)
  {
    if (reporter.socket_fd >= 0 && std::chrono::steady_clock::now() >= next_report)
    {
      reporter.send(amigobot_driver::formatStateReport(options.name, wallSeconds(), emulator.state()));
      next_report += std::chrono::duration_cast<std::chrono::steady_clock::duration>(report_period);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(reporter.socket_fd >= 0 ? 5 : 50));
  }
  emulator.stop();
  return 0;
}
