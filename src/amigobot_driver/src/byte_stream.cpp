#include "amigobot_driver/byte_stream.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace amigobot_driver
{
namespace
{
std::string errnoText(const std::string& what, int err)
{
  return what + ": " + std::strerror(err);
}

int toPollTimeoutMs(double timeout_s)
{
  if (!(timeout_s > 0.0))
  {
    return 0;
  }
  return static_cast<int>(std::ceil(timeout_s * 1000.0));
}

speed_t speedFor(int baud)
{
  switch (baud)
  {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    default:
      return B0;
  }
}
}  // namespace

bool isSupportedBaud(int baud)
{
  return speedFor(baud) != B0;
}

FdStream::FdStream(int fd, std::string description) : fd_(fd), description_(std::move(description)) {}

FdStream::~FdStream()
{
  if (fd_ >= 0)
  {
    ::close(fd_);
  }
}

void FdStream::write(const uint8_t* data, size_t size)
{
  size_t done = 0;
  while (done < size)
  {
    const ssize_t n = ::write(fd_, data + done, size - done);
    if (n > 0)
    {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR)
    {
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)
    {
      throw LinkError(errnoText("write to " + description_, errno));
    }
    pollfd p{fd_, POLLOUT, 0};
    const int r = ::poll(&p, 1, write_timeout_ms_);
    if (r == 0)
    {
      throw LinkError("write to " + description_ + " timed out (device not draining)");
    }
    if (r < 0 && errno != EINTR)
    {
      throw LinkError(errnoText("poll on " + description_, errno));
    }
    if (r > 0 && (p.revents & (POLLERR | POLLNVAL)))
    {
      throw LinkError("write to " + description_ + ": device error or hang-up");
    }
  }
}

size_t FdStream::read(uint8_t* buffer, size_t max_size, double timeout_s)
{
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, toPollTimeoutMs(timeout_s));
  if (r == 0)
  {
    return 0;
  }
  if (r < 0)
  {
    if (errno == EINTR)
    {
      return 0;
    }
    throw LinkError(errnoText("poll on " + description_, errno));
  }
  const ssize_t n = ::read(fd_, buffer, max_size);
  if (n > 0)
  {
    return static_cast<size_t>(n);
  }
  if (n == 0)
  {
    throw LinkError(description_ + ": end of stream (peer closed the connection or the device hung up)");
  }
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
  {
    return 0;
  }
  throw LinkError(errnoText("read from " + description_, errno));
}

void FdStream::flushInput()
{
  uint8_t scratch[512];
  while (::read(fd_, scratch, sizeof(scratch)) > 0)
  {}
}

SerialStream::SerialStream(const std::string& device, int baud)
  : FdStream(::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK), "serial port " + device), baud_(baud)
{
  if (fd_ < 0)
  {
    throw LinkError(errnoText("cannot open serial port " + device, errno));
  }
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0)
  {
    throw LinkError(errnoText(device + " is not a serial port (tcgetattr)", errno));
  }
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0)
  {
    throw LinkError(errnoText("cannot configure " + device, errno));
  }
  if (!setBaud(baud))
  {
    throw LinkError("cannot set " + device + " to " + std::to_string(baud) +
                    " baud (supported: 9600, 19200, 38400, 57600, 115200)");
  }
  flushInput();
}

bool SerialStream::setBaud(int baud)
{
  const speed_t speed = speedFor(baud);
  termios tio{};
  if (speed == B0 || ::tcgetattr(fd_, &tio) != 0)
  {
    return false;
  }
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd_, TCSADRAIN, &tio) != 0)
  {
    return false;
  }
  baud_ = baud;
  return true;
}

void SerialStream::flushInput()
{
  ::tcflush(fd_, TCIFLUSH);
  FdStream::flushInput();
}

std::unique_ptr<ByteStream> connectTcp(const std::string& host, int port, double timeout_s)
{
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* result = nullptr;
  const std::string where = "tcp " + host + ":" + std::to_string(port);
  const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &result);
  if (rc != 0)
  {
    throw LinkError("cannot resolve " + where + ": " + ::gai_strerror(rc));
  }
  std::string last_error = "no address";
  for (addrinfo* a = result; a != nullptr; a = a->ai_next)
  {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0)
    {
      last_error = std::strerror(errno);
      continue;
    }
    int ok = ::connect(fd, a->ai_addr, a->ai_addrlen) == 0 ? 1 : 0;
    if (!ok && errno == EINPROGRESS)
    {
      pollfd p{fd, POLLOUT, 0};
      int err = 0;
      socklen_t len = sizeof(err);
      if (::poll(&p, 1, toPollTimeoutMs(timeout_s)) == 1 && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0)
      {
        ok = err == 0;
        last_error = err == 0 ? "" : std::strerror(err);
      }
      else
      {
        last_error = "timed out";
      }
    }
    else if (!ok)
    {
      last_error = std::strerror(errno);
    }
    if (ok)
    {
      ::freeaddrinfo(result);
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));  // commands are tiny and latency matters
      return std::make_unique<FdStream>(fd, where);
    }
    ::close(fd);
  }
  ::freeaddrinfo(result);
  throw LinkError("cannot connect to " + where + ": " + last_error);
}

bool parsePortSpec(const std::string& text, PortSpec* spec, std::string* error)
{
  PortSpec s;
  std::string rest = text;
  bool forced_tcp = false;
  if (rest.rfind("tcp:", 0) == 0)
  {
    forced_tcp = true;
    rest = rest.substr(4);
  }
  if (!forced_tcp && !rest.empty() && rest[0] == '/')
  {
    s.device = rest;
    *spec = s;
    return true;
  }
  const size_t colon = rest.rfind(':');
  if (!forced_tcp && colon == std::string::npos)
  {
    *error = "port '" + text + "' is neither a device path (/dev/ttyUSB0) nor host:port (localhost:8101)";
    return false;
  }
  s.tcp = true;
  s.host = colon == std::string::npos ? rest : rest.substr(0, colon);
  if (colon != std::string::npos)
  {
    const std::string port_text = rest.substr(colon + 1);
    char* end = nullptr;
    const long port = std::strtol(port_text.c_str(), &end, 10);
    if (port_text.empty() || *end != '\0' || port < 1 || port > 65535)
    {
      *error = "port '" + text + "': TCP port '" + port_text + "' is not a number in 1..65535";
      return false;
    }
    s.tcp_port = static_cast<int>(port);
  }
  if (s.host.empty())
  {
    *error = "port '" + text + "': empty host name";
    return false;
  }
  *spec = s;
  return true;
}

std::unique_ptr<ByteStream> openByteStream(const PortSpec& spec, int baud, double tcp_connect_timeout_s)
{
  if (spec.tcp)
  {
    return connectTcp(spec.host, spec.tcp_port, tcp_connect_timeout_s);
  }
  return std::make_unique<SerialStream>(spec.device, baud);
}

PtyEndpoint::PtyEndpoint(const std::string& link_path)
  : FdStream(::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC), "pty for " + link_path), link_path_(link_path)
{
  if (fd_ < 0 || ::grantpt(fd_) != 0 || ::unlockpt(fd_) != 0)
  {
    throw LinkError(errnoText("cannot create a pseudo-terminal", errno));
  }
  char name[128];
  if (::ptsname_r(fd_, name, sizeof(name)) != 0)
  {
    throw LinkError(errnoText("ptsname", errno));
  }
  slave_path_ = name;
  slave_keepalive_fd_ = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave_keepalive_fd_ < 0)
  {
    throw LinkError(errnoText("cannot open pty slave " + slave_path_, errno));
  }
  // Raw line discipline: no echo of client bytes back into the master, no CR/LF mangling.
  termios tio{};
  ::tcgetattr(slave_keepalive_fd_, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(slave_keepalive_fd_, TCSANOW, &tio);
  ::unlink(link_path_.c_str());
  if (::symlink(slave_path_.c_str(), link_path_.c_str()) != 0)
  {
    throw LinkError(errnoText("cannot create symlink " + link_path_ + " -> " + slave_path_, errno));
  }
}

PtyEndpoint::~PtyEndpoint()
{
  char target[128] = {0};
  // Remove the link only if it still points at this pty (a newer endpoint may have replaced it).
  if (::readlink(link_path_.c_str(), target, sizeof(target) - 1) > 0 && slave_path_ == target)
  {
    ::unlink(link_path_.c_str());
  }
  if (slave_keepalive_fd_ >= 0)
  {
    ::close(slave_keepalive_fd_);
  }
}

TcpListener::TcpListener(int port, const std::string& bind_address)
{
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0)
  {
    throw LinkError(errnoText("socket", errno));
  }
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (::inet_pton(AF_INET, bind_address.c_str(), &addr.sin_addr) != 1)
  {
    ::close(fd_);
    throw LinkError("bad bind address " + bind_address);
  }
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 || ::listen(fd_, 1) != 0)
  {
    const int err = errno;
    ::close(fd_);
    throw LinkError(errnoText("cannot listen on " + bind_address + ":" + std::to_string(port), err));
  }
  socklen_t len = sizeof(addr);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

TcpListener::~TcpListener()
{
  ::close(fd_);
}

std::unique_ptr<FdStream> TcpListener::accept(double timeout_s)
{
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, toPollTimeoutMs(timeout_s)) != 1)
  {
    return nullptr;
  }
  const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd < 0)
  {
    return nullptr;
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  return std::make_unique<FdStream>(fd, "tcp client on port " + std::to_string(port_));
}

}  // namespace amigobot_driver
