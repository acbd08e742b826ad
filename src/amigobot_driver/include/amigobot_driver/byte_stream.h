// One byte-stream interface for the robot link, with a serial port (termios, raw 8N1) and a TCP client
// (MobileSim/AMRISim, WiBox). Also the robot-side endpoints the emulator uses: a pseudo-terminal and a TCP
// listener. Errors are reported as LinkError with a message naming the device and the errno text.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "amigobot_driver/protocol.h"

namespace amigobot_driver
{
class LinkError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

class ByteStream
{
public:
  ByteStream() = default;
  ByteStream(const ByteStream&) = delete;
  ByteStream& operator=(const ByteStream&) = delete;
  virtual ~ByteStream() = default;

  // Writes all bytes (waits up to 1 s for the device); throws LinkError. Safe to call from another thread
  // than read().
  virtual void write(const uint8_t* data, size_t size) = 0;
  void write(const Bytes& bytes) { write(bytes.data(), bytes.size()); }
  // Reads up to max_size bytes, waiting at most timeout_s [s]; returns 0 on timeout. Throws LinkError on
  // end of stream or error.
  virtual size_t read(uint8_t* buffer, size_t max_size, double timeout_s) = 0;
  // Discards unread input.
  virtual void flushInput() {}
  // Serial only: changes the line speed; false if unsupported.
  virtual bool setBaud(int /*baud*/) { return false; }
  virtual int baud() const { return 0; }
  virtual bool isSerial() const { return false; }
  virtual std::string description() const = 0;
};

// A stream over a file descriptor it owns (pty master, accepted socket, serial device).
class FdStream : public ByteStream
{
public:
  FdStream(int fd, std::string description);
  ~FdStream() override;
  FdStream(const FdStream&) = delete;  // owns the descriptor
  FdStream& operator=(const FdStream&) = delete;
  using ByteStream::write;
  void write(const uint8_t* data, size_t size) override;
  size_t read(uint8_t* buffer, size_t max_size, double timeout_s) override;
  void flushInput() override;
  std::string description() const override { return description_; }
  int fd() const { return fd_; }
  // How long write() waits for a device that does not drain (default 1 s).
  void setWriteTimeout(double timeout_s) { write_timeout_ms_ = static_cast<int>(timeout_s * 1000.0); }

protected:
  int fd_;
  std::string description_;
  int write_timeout_ms_ = 1000;
};

class SerialStream : public FdStream
{
public:
  // Opens the device raw 8N1, no flow control, at baud (9600, 19200, 38400, 57600, 115200). Throws LinkError.
  SerialStream(const std::string& device, int baud);
  bool setBaud(int baud) override;
  int baud() const override { return baud_; }
  bool isSerial() const override { return true; }
  void flushInput() override;

private:
  int baud_;
};

// Connects to host:port within timeout_s; throws LinkError.
std::unique_ptr<ByteStream> connectTcp(const std::string& host, int port, double timeout_s);

// "port" parameter: a device path (/dev/ttyUSB0), "host:port", "tcp:host" or "tcp:host:port" (default 8101).
struct PortSpec
{
  bool tcp = false;
  std::string device;  // serial
  std::string host;    // tcp
  int tcp_port = 8101;
};
constexpr int DEFAULT_TCP_PORT = 8101;
// Returns false with *error for a string that is neither.
bool parsePortSpec(const std::string& text, PortSpec* spec, std::string* error);
std::unique_ptr<ByteStream> openByteStream(const PortSpec& spec, int baud, double tcp_connect_timeout_s);

bool isSupportedBaud(int baud);

// Robot side: a pseudo-terminal whose slave is symlinked at link_path (replacing an old symlink). The
// emulator keeps a slave descriptor open so the master never sees a hang-up between clients.
class PtyEndpoint : public FdStream
{
public:
  explicit PtyEndpoint(const std::string& link_path);
  ~PtyEndpoint() override;
  PtyEndpoint(const PtyEndpoint&) = delete;  // owns the slave descriptor and the symlink
  PtyEndpoint& operator=(const PtyEndpoint&) = delete;
  const std::string& slavePath() const { return slave_path_; }

private:
  std::string link_path_;
  std::string slave_path_;
  int slave_keepalive_fd_ = -1;
};

// Robot side: a listening TCP socket (port 0 = any free port).
class TcpListener
{
public:
  explicit TcpListener(int port, const std::string& bind_address = "127.0.0.1");
  TcpListener(const TcpListener&) = delete;
  TcpListener& operator=(const TcpListener&) = delete;
  ~TcpListener();
  // Waits up to timeout_s for a client; nullptr on timeout.
  std::unique_ptr<FdStream> accept(double timeout_s);
  int port() const { return port_; }

private:
  int fd_ = -1;
  int port_ = 0;
};

}  // namespace amigobot_driver
