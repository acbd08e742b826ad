// Session and RobotClient against the emulator over a pseudo-terminal (and TCP): handshake, a robot left
// open, a robot that never answers, corrupt streams, link drop and reconnection, HOSTBAUD, watchdog, CLOSE.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "amigobot_driver/emulator.h"
#include "amigobot_driver/robot_client.h"
#include "amigobot_driver/session.h"

namespace amigobot_driver
{
namespace
{
std::string ptyPath()
{
  static int counter = 0;
  return "/tmp/amigobot_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
}

SessionOptions fastOptions()
{
  SessionOptions o;
  o.sync_timeout_s = 0.3;
  o.max_sync_misses = 3;
  o.config_timeout_s = 0.5;
  return o;
}

std::unique_ptr<Session> openSession(const std::string& path, const SessionOptions& options)
{
  return std::make_unique<Session>(std::make_unique<SerialStream>(path, 9600), options);
}

void sleepFor(double s)
{
  std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

// Polls until pred() or timeout; returns pred().
template <typename Pred>
bool waitUntil(Pred pred, double timeout_s)
{
  const double end = monotonicSeconds() + timeout_s;
  while (!pred() && monotonicSeconds() < end)
  {
    sleepFor(0.01);
  }
  return pred();
}

ClientOptions clientOptions(const std::string& port)
{
  ClientOptions o;
  o.port = port;
  o.session = fastOptions();
  o.reconnect_delay_s = 0.1;
  o.cmd_vel_timeout_s = 0.5;
  return o;
}
}  // namespace

TEST(Handshake, ConnectsReadsConfigAndReceivesSipsAtTheCycleRate)
{
  const std::string path = ptyPath();
  EmulatorOptions eo;
  eo.name = "emu1";
  RobotEmulator emulator(eo);
  emulator.startPty(path);
  auto session = openSession(path, fastOptions());
  ConnectInfo info;
  std::string error;
  ASSERT_TRUE(session->connect(&info, &error)) << error;
  EXPECT_EQ("emu1", info.identity.name);
  EXPECT_EQ("Pioneer", info.identity.robot_class);
  EXPECT_EQ("amigo-sh", info.identity.subtype);
  EXPECT_DOUBLE_EQ(1.0, info.params.dist_conv_mm);
  ASSERT_TRUE(info.has_config);
  EXPECT_EQ(100, info.config.sip_cycle_ms);
  EXPECT_EQ("EMU-1.0", info.config.firmware_version);
  EXPECT_FALSE(info.closed_stale_session);
  EXPECT_EQ(3, info.sync_attempts);
  EXPECT_EQ(EmulatorState::OPEN, emulator.state().session);
  int sips = 0;
  const double start = monotonicSeconds();
  while (monotonicSeconds() - start < 1.0)
  {
    ASSERT_TRUE(session->poll(
        0.05, [&sips](const SipData&, double) { ++sips; }, &error))
        << error;
  }
  EXPECT_GE(sips, 8);
  EXPECT_LE(sips, 12);
  EXPECT_NEAR(10.0, session->stats().sip_rate_hz, 1.5);
  EXPECT_EQ(0u, session->stats().parser.errors());
  session->close();
  EXPECT_TRUE(waitUntil([&] { return emulator.state().session == EmulatorState::UNSYNCED; }, 1.0));
}

TEST(Handshake, ClosesARobotLeftOpenByAnEarlierClient)
{
  const std::string path = ptyPath();
  EmulatorOptions eo;
  eo.faults.start_open = true;
  RobotEmulator emulator(eo);
  emulator.startPty(path);
  sleepFor(0.3);  // the stale session is streaming SIPs into the line
  auto session = openSession(path, fastOptions());
  ConnectInfo info;
  std::string error;
  ASSERT_TRUE(session->connect(&info, &error)) << error;
  EXPECT_TRUE(info.closed_stale_session);
  EXPECT_GE(emulator.state().sessions_closed, 1u);
  EXPECT_EQ(EmulatorState::OPEN, emulator.state().session);
}

TEST(Handshake, FailsClearlyWithinTheTimeoutWhenTheRobotNeverAnswers)
{
  const std::string path = ptyPath();
  EmulatorOptions eo;
  eo.faults.never_answer = true;
  RobotEmulator emulator(eo);
  emulator.startPty(path);
  auto session = openSession(path, fastOptions());
  ConnectInfo info;
  std::string error;
  const double start = monotonicSeconds();
  EXPECT_FALSE(session->connect(&info, &error));
  const double elapsed = monotonicSeconds() - start;
  // 3 misses x 0.3 s, plus the CLOSE-at-every-baud burst.
  EXPECT_GT(elapsed, 0.85);
  EXPECT_LT(elapsed, 1.5);
  EXPECT_NE(std::string::npos, error.find("no robot responding")) << error;
  EXPECT_NE(std::string::npos, error.find(path)) << error;
  EXPECT_NE(std::string::npos, error.find("9600 baud")) << error;
  // The serial recovery path sent CLOSE at several bauds after the second miss.
  int closes = 0;
  for (const auto& c : emulator.commands())
  {
    closes += c.command == protocol::CLOSE && c.has_int ? 1 : 0;
  }
  EXPECT_EQ(5, closes);
}

TEST(Handshake, RefusesAnUnknownSubtypeUnlessOverridden)
{
  const std::string path = ptyPath();
  EmulatorOptions eo;
  eo.subtype = "p3dx";
  RobotEmulator emulator(eo);
  emulator.startPty(path);
  {
    auto session = openSession(path, fastOptions());
    ConnectInfo info;
    std::string error;
    EXPECT_FALSE(session->connect(&info, &error));
    EXPECT_NE(std::string::npos, error.find("'p3dx'")) << error;
  }
  SessionOptions forced = fastOptions();
  forced.subtype_override = "amigo";
  auto session = openSession(path, forced);
  ConnectInfo info;
  std::string error;
  ASSERT_TRUE(session->connect(&info, &error)) << error;
  EXPECT_EQ("amigo", info.params.subtype);
  ASSERT_FALSE(info.warnings.empty());
}

TEST(Handshake, SwitchesToTheHostBaudWhenAsked)
{
  const std::string path = ptyPath();
  RobotEmulator emulator(EmulatorOptions{});
  emulator.startPty(path);
  SessionOptions o = fastOptions();
  o.switch_baud = 38400;
  auto session = openSession(path, o);
  ConnectInfo info;
  std::string error;
  ASSERT_TRUE(session->connect(&info, &error)) << error;
  EXPECT_TRUE(info.baud_switched);
  EXPECT_EQ(38400, info.baud);
  EXPECT_EQ(38400, session->stream().baud());
  EXPECT_EQ(38400, emulator.state().host_baud);
}

TEST(Handshake, WorksOverTcpLikeMobileSim)
{
  RobotEmulator emulator(EmulatorOptions{});
  emulator.startTcp(0);
  PortSpec spec;
  std::string error;
  ASSERT_TRUE(parsePortSpec("localhost:" + std::to_string(emulator.tcpPort()), &spec, &error)) << error;
  Session session(openByteStream(spec, 9600, 1.0), fastOptions());
  ConnectInfo info;
  ASSERT_TRUE(session.connect(&info, &error)) << error;
  EXPECT_EQ(0, info.baud);
  int sips = 0;
  ASSERT_TRUE(session.poll(
      0.35, [&sips](const SipData&, double) { ++sips; }, &error))
      << error;
  EXPECT_GE(sips, 2);
}

TEST(PortSpec, ParsesDevicesAndTcpAddresses)
{
  PortSpec s;
  std::string error;
  ASSERT_TRUE(parsePortSpec("/dev/ttyUSB0", &s, &error));
  EXPECT_FALSE(s.tcp);
  EXPECT_EQ("/dev/ttyUSB0", s.device);
  ASSERT_TRUE(parsePortSpec("10.0.126.32:8101", &s, &error));
  EXPECT_TRUE(s.tcp);
  EXPECT_EQ("10.0.126.32", s.host);
  EXPECT_EQ(8101, s.tcp_port);
  ASSERT_TRUE(parsePortSpec("tcp:localhost", &s, &error));
  EXPECT_EQ(DEFAULT_TCP_PORT, s.tcp_port);
  ASSERT_TRUE(parsePortSpec("tcp:robot2:8102", &s, &error));
  EXPECT_EQ("robot2", s.host);
  EXPECT_EQ(8102, s.tcp_port);
  EXPECT_FALSE(parsePortSpec("ttyUSB0", &s, &error));
  EXPECT_NE(std::string::npos, error.find("neither a device path"));
  EXPECT_FALSE(parsePortSpec("localhost:99999", &s, &error));
  EXPECT_FALSE(parsePortSpec(":8101", &s, &error));
}

TEST(Options, ValidationNamesTheBadOption)
{
  ClientOptions o;
  EXPECT_EQ("", o.validate());
  o.baud = 4800;
  o.cmd_vel_timeout_s = 0.0;
  o.session.switch_baud = 1234;
  o.session.subtype_override = "p3dx";
  const std::string problems = o.validate();
  EXPECT_NE(std::string::npos, problems.find("baud = 4800"));
  EXPECT_NE(std::string::npos, problems.find("cmd_vel_timeout = 0"));
  EXPECT_NE(std::string::npos, problems.find("switch_baud = 1234"));
  EXPECT_NE(std::string::npos, problems.find("subtype = 'p3dx'"));
  EXPECT_THROW(RobotClient(o, ClientCallbacks{}), std::invalid_argument);
}

TEST(Client, SurvivesCorruptGarbledAndTruncatedPackets)
{
  const std::string path = ptyPath();
  EmulatorOptions eo;
  eo.faults.corrupt_every = 5;
  eo.faults.garbage_every = 3;
  eo.faults.truncate_every = 11;
  RobotEmulator emulator(eo);
  emulator.startPty(path);
  std::atomic<int> sips{0};
  ClientCallbacks cb;
  cb.on_sip = [&sips](const SipData&, const OdometryIntegrator&, double) { ++sips; };
  RobotClient client(clientOptions(path), cb);
  client.start();
  ASSERT_TRUE(waitUntil([&] { return client.status().state == LinkState::CONNECTED; }, 8.0))
      << client.status().last_error;
  sips = 0;
  sleepFor(1.5);
  const ClientStatus status = client.status();
  EXPECT_EQ(LinkState::CONNECTED, status.state);
  EXPECT_EQ(1, status.connections);
  // About 15 SIPs in 1.5 s; every 5th and 11th packet is lost: expect 10-13 good ones.
  EXPECT_GE(sips.load(), 9);
  EXPECT_LE(sips.load(), 14);
  EXPECT_GE(status.link.parser.bad_checksums + status.link.parser.truncated, 2u);
  EXPECT_GT(status.link.parser.garbage_bytes, 0u);
  client.stop();
}

TEST(Client, ReconnectsAfterTheLinkDropsAndKeepsOdometryContinuous)
{
  const std::string path = ptyPath();
  RobotEmulator emulator(EmulatorOptions{});
  emulator.startPty(path);
  std::atomic<int> disconnects{0};
  std::mutex pose_mutex;
  Pose2D last_pose;
  ClientCallbacks cb;
  cb.on_disconnected = [&disconnects](const std::string&) { ++disconnects; };
  cb.on_sip = [&](const SipData&, const OdometryIntegrator& odom, double) {
    std::lock_guard<std::mutex> lock(pose_mutex);
    last_pose = odom.pose();
  };
  RobotClient client(clientOptions(path), cb);
  client.start();
  ASSERT_TRUE(waitUntil([&] { return client.status().state == LinkState::CONNECTED; }, 3.0));
  // Drive 0.2 m/s for 1 s, keeping the command fresh.
  for (int i = 0; i < 10; ++i)
  {
    client.command(0.2, 0.0);
    sleepFor(0.1);
  }
  client.command(0.0, 0.0);
  sleepFor(1.5);
  double x_before = 0.0;
  {
    std::lock_guard<std::mutex> lock(pose_mutex);
    x_before = last_pose.x;
  }
  EXPECT_NEAR(emulator.state().true_pose.x, x_before, 0.002);
  emulator.dropLink(0.5);
  ASSERT_TRUE(waitUntil([&] { return disconnects.load() == 1; }, 2.0));
  ASSERT_TRUE(waitUntil([&] { return client.status().connections == 2; }, 4.0)) << client.status().last_error;
  // Over a pty the robot stayed open through the cable pull, so the second handshake had to close it first.
  EXPECT_TRUE(client.status().info.closed_stale_session);
  sleepFor(0.3);
  {
    // Released before stop(): the client's thread may be waiting for it in the odometry callback.
    std::lock_guard<std::mutex> lock(pose_mutex);
    EXPECT_NEAR(x_before, last_pose.x, 0.001);
    EXPECT_NEAR(emulator.state().true_pose.x, last_pose.x, 0.002);
  }
  client.stop();
}

TEST(Client, WatchdogStopsTheRobotAfterCmdVelTimeout)
{
  const std::string path = ptyPath();
  RobotEmulator emulator(EmulatorOptions{});
  emulator.startPty(path);
  ClientOptions o = clientOptions(path);
  o.cmd_vel_timeout_s = 0.3;
  RobotClient client(o, ClientCallbacks{});
  client.start();
  ASSERT_TRUE(waitUntil([&] { return client.status().state == LinkState::CONNECTED; }, 3.0));
  emulator.clearCommands();
  client.command(0.25, 0.1);
  const double sent = monotonicSeconds();
  // VEL and RVEL are two packets: wait for both (under load the check may fall between them).
  ASSERT_TRUE(
      waitUntil([&] { return emulator.state().target_v_mm_s == 250.0 && emulator.state().target_w_deg_s == 6.0; }, 0.5))
      << "target " << emulator.state().target_v_mm_s << " mm/s, " << emulator.state().target_w_deg_s
      << " deg/s (0.1 rad/s = 5.7 deg/s, rounded to 6)";
  ASSERT_TRUE(waitUntil([&] { return emulator.state().target_v_mm_s == 0.0; }, 1.0));
  const double stopped = monotonicSeconds() - sent;
  EXPECT_GT(stopped, 0.3);
  EXPECT_LT(stopped, 0.45);
  EXPECT_TRUE(client.status().watchdog_stopped);
  EXPECT_EQ(1u, client.status().watchdog_stops);
  EXPECT_EQ(0.0, emulator.state().target_w_deg_s);
  // NaN never reaches the robot: it is a stop.
  client.command(0.2, 0.0);
  ASSERT_TRUE(waitUntil([&] { return emulator.state().target_v_mm_s == 200.0; }, 0.5));
  client.command(std::nan(""), 0.0);
  EXPECT_TRUE(waitUntil([&] { return emulator.state().target_v_mm_s == 0.0; }, 0.2));
  client.stop();
}

TEST(Client, Vel2DrivesTheWheelsAndClampsToTheRobotLimits)
{
  const std::string path = ptyPath();
  EmulatorOptions eo;
  eo.max_vel_mm_s = 500.0;  // reported in CONFIG as TransVelMax
  RobotEmulator emulator(eo);
  emulator.startPty(path);
  ClientOptions o = clientOptions(path);
  o.session.use_vel2 = true;
  RobotClient client(o, ClientCallbacks{});
  client.start();
  ASSERT_TRUE(waitUntil([&] { return client.status().state == LinkState::CONNECTED; }, 3.0));
  EXPECT_DOUBLE_EQ(0.5, client.status().info.max_linear_m_s);
  client.command(2.0, 0.0);  // clamped to 0.5 m/s: 25 VEL2 units per wheel
  ASSERT_TRUE(waitUntil([&] { return emulator.state().target_v_mm_s == 500.0; }, 0.5));
  EXPECT_TRUE(client.status().applied.clamped);
  client.command(0.0, 0.44);  // 0.44 rad/s -> +-40 mm/s per wheel = +-2 units
  ASSERT_TRUE(waitUntil([&] { return emulator.state().target_v_mm_s == 0.0; }, 0.5));
  EXPECT_NEAR(0.44 * 180.0 / M_PI, emulator.state().target_w_deg_s, 0.2);
  client.stop();
}

TEST(Client, CarriesTheRoundingRemainderSoTheMeanTurnRateIsSent)
{
  // 0.3 deg/s, 100 commands: rounded alone, RVEL carries 0 every time; carried, 30 ones. The emulator's target
  // follows each command as the protocol carried it.
  constexpr double DEG = M_PI / 180.0;
  for (const bool carry : {true, false})
  {
    const std::string path = ptyPath();
    RobotEmulator emulator{EmulatorOptions{}};
    emulator.startPty(path);
    ClientOptions o = clientOptions(path);
    o.session.carry_remainder = carry;
    RobotClient client(o, ClientCallbacks{});
    client.start();
    ASSERT_TRUE(waitUntil([&] { return client.status().state == LinkState::CONNECTED; }, 3.0));
    double sum_deg = 0.0;
    for (int k = 0; k < 100; ++k)
    {
      const VelocityCommand c = client.command(0.2, 0.3 * DEG);
      const double sent_deg = c.sent_angular_rad_s / DEG;
      EXPECT_NEAR(sent_deg, std::round(sent_deg), 1e-9);
      EXPECT_NEAR(c.sent_linear_m_s, 0.2, 1e-12);
      sum_deg += sent_deg;
      ASSERT_TRUE(waitUntil([&] { return std::abs(emulator.state().target_w_deg_s - sent_deg) < 1e-9; }, 0.5))
          << "command " << k << ": sent " << sent_deg << " deg/s, the emulator's target is "
          << emulator.state().target_w_deg_s;
    }
    EXPECT_NEAR(sum_deg, carry ? 30.0 : 0.0, 0.5 + 1e-9) << (carry ? "carrying" : "rounding");
    // A stop is an exact zero and forgets the carry: the next small command starts afresh.
    EXPECT_EQ(client.command(0.0, 0.0).sent_angular_rad_s, 0.0);
    EXPECT_EQ(client.command(0.2, 0.3 * DEG).sent_angular_rad_s, 0.0);
    client.stop();
  }
}

TEST(Client, StopDisablesTheMotorsAndClosesTheSession)
{
  const std::string path = ptyPath();
  RobotEmulator emulator(EmulatorOptions{});
  emulator.startPty(path);
  RobotClient client(clientOptions(path), ClientCallbacks{});
  client.start();
  ASSERT_TRUE(waitUntil([&] { return emulator.state().motors_enabled; }, 3.0));
  EXPECT_TRUE(emulator.state().sonar_enabled);
  client.stop();
  EXPECT_FALSE(emulator.state().motors_enabled);
  EXPECT_EQ(EmulatorState::UNSYNCED, emulator.state().session);
  EXPECT_EQ(1u, emulator.state().sessions_closed);
}

TEST(Client, KeepAliveHoldsTheFirmwareWatchdogOff)
{
  const std::string path = ptyPath();
  EmulatorOptions eo;
  eo.watchdog_s = 0.8;
  RobotEmulator emulator(eo);
  emulator.startPty(path);
  RobotClient client(clientOptions(path), ClientCallbacks{});
  client.start();
  ASSERT_TRUE(waitUntil([&] { return client.status().state == LinkState::CONNECTED; }, 3.0));
  sleepFor(2.0);  // no cmd_vel at all: the driver must still talk to the robot
  EXPECT_FALSE(emulator.state().watchdog_halted);
  client.stop();
}

}  // namespace amigobot_driver

namespace amigobot_driver
{
TEST(Client, ReconnectsOverTcpAfterTheEmulatorDropsTheClient)
{
  EmulatorOptions eo;
  eo.faults.drop_link_after_s = 1.0;  // the emulator's own fault option (amigobot_emulator --drop-after)
  eo.faults.drop_duration_s = 0.3;
  RobotEmulator emulator(eo);
  emulator.startTcp(0);
  ClientOptions o;
  o.port = "tcp:127.0.0.1:" + std::to_string(emulator.tcpPort());
  o.session.sync_timeout_s = 0.3;
  o.reconnect_delay_s = 0.1;
  RobotClient client(o, ClientCallbacks{});
  client.start();
  ASSERT_TRUE(waitUntil([&] { return client.status().connections == 1; }, 3.0));
  ASSERT_TRUE(waitUntil([&] { return client.status().connections == 2; }, 4.0)) << client.status().last_error;
  EXPECT_EQ(1u, emulator.state().link_drops);
  // Over TCP the emulator ends the session with the connection (as AMRISim does): a fresh handshake.
  EXPECT_FALSE(client.status().info.closed_stale_session);
  EXPECT_EQ(LinkState::CONNECTED, client.status().state);
  client.stop();
}
}  // namespace amigobot_driver

namespace amigobot_driver
{
// The true-state report is parsed by other programs (the stand-in fleet's pose bridge): its bytes are the contract.
TEST(StateReport, FormatsTheTruePoseSpeedsAndMotorState)
{
  EmulatorState state;
  state.true_pose = {1.25, -0.5, 3.0};
  state.v_mm_s = 250.0;
  state.w_deg_s = -90.0;
  state.motors_enabled = true;
  state.session = EmulatorState::OPEN;
  state.link_up = true;
  EXPECT_EQ(formatStateReport("robot3", 1766000000.125, state),
            "amigobot_emulator_state 1 robot3 1766000000.125000 1.250000 -0.500000 3.000000 0.2500 -1.5708 1 1");
  state.motors_enabled = false;
  state.link_up = false;
  state.v_mm_s = 0.0;
  state.w_deg_s = 0.0;
  EXPECT_EQ(formatStateReport("robot3", 2.0, state),
            "amigobot_emulator_state 1 robot3 2.000000 1.250000 -0.500000 3.000000 0.0000 0.0000 0 0");
}
}  // namespace amigobot_driver
