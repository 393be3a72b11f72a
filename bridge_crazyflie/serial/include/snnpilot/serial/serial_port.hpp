// A termios serial port in raw mode (no DDS): open, set any baud the device takes, read with a timeout.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

namespace snnpilot::serial {

class SerialPort {
 public:
  SerialPort() = default;
  /// Opens `device` raw (8N1, no flow control) at `baud`. Throws Error naming the device and the reason
  /// (no such device, permission, a baud the driver refuses).
  SerialPort(const std::string& device, int baud);
  /// Wraps an already open descriptor (e.g. one end of a pseudo-terminal); takes ownership.
  static SerialPort from_fd(int fd, int baud, const std::string& name);
  ~SerialPort();
  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  bool is_open() const { return fd_ >= 0; }
  const std::string& name() const { return name_; }
  int fd() const { return fd_; }

  /// Reads what is available, waiting at most `timeout` for the first byte. Returns the byte count
  /// (0 on timeout), or -1 on an error (the port went away).
  long read_some(std::uint8_t* buf, std::size_t n, std::chrono::microseconds timeout);
  /// Writes all bytes (waits for the driver); false on error.
  bool write_all(const std::uint8_t* buf, std::size_t n);
  void close();

 private:
  void configure(int baud);
  int fd_ = -1;
  std::string name_;
};

/// The termios speed constant of `baud`; throws Error for a rate termios does not know.
unsigned int baud_constant(int baud);

}  // namespace snnpilot::serial
