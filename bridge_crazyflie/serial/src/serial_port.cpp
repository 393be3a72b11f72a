#include "snnpilot/serial/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "snnpilot/common/error.hpp"

namespace snnpilot::serial {

unsigned int baud_constant(int baud) {
  switch (baud) {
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
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 576000:
      return B576000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 1500000:
      return B1500000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    default:
      throw Error("baud " + std::to_string(baud) +
                  " is not a termios rate (use 9600 … 3000000, e.g. 460800 for the SNN deck)");
  }
}

SerialPort::SerialPort(const std::string& device, int baud) : name_(device) {
  fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw Error("cannot open serial device " + device + ": " + std::strerror(errno));
  try {
    configure(baud);
  } catch (...) {
    close();
    throw;
  }
}

SerialPort SerialPort::from_fd(int fd, int baud, const std::string& name) {
  SerialPort p;
  p.fd_ = fd;
  p.name_ = name;
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  p.configure(baud);
  return p;
}

void SerialPort::configure(int baud) {
  termios t{};
  if (::tcgetattr(fd_, &t) != 0) throw Error(name_ + " is not a terminal device: " + std::strerror(errno));
  ::cfmakeraw(&t);
  const auto speed = baud_constant(baud);
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
  t.c_cflag |= (CLOCAL | CREAD);
  t.c_cflag &= ~(CSTOPB | CRTSCTS);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (::tcsetattr(fd_, TCSANOW, &t) != 0)
    throw Error(name_ + " refused baud " + std::to_string(baud) + ": " + std::strerror(errno));
  ::tcflush(fd_, TCIOFLUSH);
}

SerialPort::~SerialPort() {
  close();
}

SerialPort::SerialPort(SerialPort&& o) noexcept : fd_(std::exchange(o.fd_, -1)), name_(std::move(o.name_)) {}

SerialPort& SerialPort::operator=(SerialPort&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = std::exchange(o.fd_, -1);
    name_ = std::move(o.name_);
  }
  return *this;
}

void SerialPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

long SerialPort::read_some(std::uint8_t* buf, std::size_t n, std::chrono::microseconds timeout) {
  if (fd_ < 0) return -1;
  pollfd p{fd_, POLLIN, 0};
  const int ms = static_cast<int>((timeout.count() + 999) / 1000);
  const int r = ::poll(&p, 1, ms);
  if (r < 0) return errno == EINTR ? 0 : -1;
  if (r == 0) return 0;
  if (p.revents & (POLLERR | POLLNVAL)) return -1;
  const ssize_t got = ::read(fd_, buf, n);
  if (got < 0) return (errno == EAGAIN || errno == EINTR) ? 0 : -1;
  if (got == 0 && (p.revents & POLLHUP)) return -1;
  return static_cast<long>(got);
}

bool SerialPort::write_all(const std::uint8_t* buf, std::size_t n) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd_, buf + done, n - done);
    if (w < 0) {
      if (errno == EAGAIN || errno == EINTR) {
        pollfd p{fd_, POLLOUT, 0};
        ::poll(&p, 1, 5);
        continue;
      }
      return false;
    }
    done += static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace snnpilot::serial
