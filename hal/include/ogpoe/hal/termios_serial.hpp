// termios (Linux/POSIX) implementation of SerialPort: a tty device (/dev/ttyUSB0) or one side
// of a pseudo-terminal pair (openpty, for HIL and host tests), raw 8N1, non-blocking.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ogpoe/hal/serial_port.hpp"

namespace ogpoe::hal {

/// Non-blocking termios serial port. Not copyable. One thread at a time.
class TermiosSerialPort final : public SerialPort {
 public:
  TermiosSerialPort() noexcept = default;
  ~TermiosSerialPort() override;
  TermiosSerialPort(const TermiosSerialPort&) = delete;
  TermiosSerialPort& operator=(const TermiosSerialPort&) = delete;

  /// Opens `path` (O_NOCTTY|O_NONBLOCK), raw mode (cfmakeraw), 8N1, no flow control,
  /// VMIN=0/VTIME=0, CLOCAL|CREAD, flushes both queues. baud must be a standard rate
  /// (9600 ... 921600). Context: init-only. Error: errno_value() holds the cause.
  IoStatus init(const char* path, std::uint32_t baud) noexcept;
  /// Same on an already open descriptor (takes ownership), e.g. a pty from openpty().
  IoStatus init_fd(int fd, std::uint32_t baud) noexcept;
  /// Changes the line rate (NDI COMM). Context: not RT (tcsetattr).
  IoStatus set_baud(std::uint32_t baud) noexcept;
  /// Sends a break (the NDI reset: the tracker answers RESET at 9600 baud). Not RT.
  IoStatus send_break() noexcept;
  void close() noexcept;
  int errno_value() const noexcept { return last_errno_; }
  int fd() const noexcept { return fd_; }

  IoStatus write(const std::uint8_t* data, std::size_t len, std::size_t& written) noexcept override;
  /// read(); timestamp_ns = CLOCK_MONOTONIC right after the read returned. A hang-up
  /// (read() == 0 on a pty whose other side closed, EIO) is an Error (+rx_errors).
  IoStatus read(std::uint8_t* out, std::size_t capacity, SerialChunk& chunk) noexcept override;
  std::uint32_t baud() const noexcept override { return baud_; }
  const SerialCounters& counters() const noexcept override { return counters_; }

 private:
  int fd_ = -1;
  int last_errno_ = 0;
  std::uint32_t baud_ = 0;
  SerialCounters counters_{};
};

/// Opens a pseudo-terminal pair in raw mode; both descriptors are non-blocking and close-on-exec.
/// `slave_name` (optional, >= 64 bytes) receives the slave's path. Context: init-only.
IoStatus open_pty_pair(int& master_fd, int& slave_fd, char* slave_name,
                       std::size_t slave_name_len) noexcept;

}  // namespace ogpoe::hal
