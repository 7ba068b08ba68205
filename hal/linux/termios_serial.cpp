#include "ogpoe/hal/termios_serial.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace ogpoe::hal {

namespace {
bool speed_of(std::uint32_t baud, speed_t& out) noexcept {
  switch (baud) {
    case 9600:
      out = B9600;
      return true;
    case 19200:
      out = B19200;
      return true;
    case 38400:
      out = B38400;
      return true;
    case 57600:
      out = B57600;
      return true;
    case 115200:
      out = B115200;
      return true;
    case 230400:
      out = B230400;
      return true;
    case 460800:
      out = B460800;
      return true;
    case 921600:
      out = B921600;
      return true;
    default:
      return false;
  }
}

bool make_raw(int fd, std::uint32_t baud) noexcept {
  speed_t sp{};
  if (!speed_of(baud, sp)) {
    errno = EINVAL;
    return false;
  }
  termios t{};
  if (tcgetattr(fd, &t) < 0) return false;
  cfmakeraw(&t);
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
  t.c_cflag |= CS8 | CLOCAL | CREAD;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (cfsetispeed(&t, sp) < 0 || cfsetospeed(&t, sp) < 0) return false;
  return tcsetattr(fd, TCSANOW, &t) == 0;
}
}  // namespace

TermiosSerialPort::~TermiosSerialPort() {
  close();
}

void TermiosSerialPort::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

IoStatus TermiosSerialPort::init(const char* path, std::uint32_t baud) noexcept {
  close();
  if (path == nullptr) {
    last_errno_ = EINVAL;
    return IoStatus::Error;
  }
  const int fd = ::open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    last_errno_ = errno;
    return IoStatus::Error;
  }
  return init_fd(fd, baud);
}

IoStatus TermiosSerialPort::init_fd(int fd, std::uint32_t baud) noexcept {
  if (fd != fd_) close();
  const int fl = fcntl(fd, F_GETFL);
  if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0 || !make_raw(fd, baud)) {
    last_errno_ = errno;
    ::close(fd);
    return IoStatus::Error;
  }
  tcflush(fd, TCIOFLUSH);
  fd_ = fd;
  baud_ = baud;
  last_errno_ = 0;
  return IoStatus::Ok;
}

IoStatus TermiosSerialPort::set_baud(std::uint32_t baud) noexcept {
  if (fd_ < 0 || !make_raw(fd_, baud)) {
    last_errno_ = fd_ < 0 ? EBADF : errno;
    return IoStatus::Error;
  }
  baud_ = baud;
  return IoStatus::Ok;
}

IoStatus TermiosSerialPort::send_break() noexcept {
  if (fd_ < 0 || tcsendbreak(fd_, 0) < 0) {
    last_errno_ = fd_ < 0 ? EBADF : errno;
    return IoStatus::Error;
  }
  return IoStatus::Ok;
}

IoStatus TermiosSerialPort::write(const std::uint8_t* data, std::size_t len,
                                  std::size_t& written) noexcept {
  written = 0;
  if (fd_ < 0) {
    ++counters_.tx_errors;
    return IoStatus::Error;
  }
  if (len == 0) return IoStatus::Ok;
  for (;;) {
    const ssize_t n = ::write(fd_, data, len);
    if (n > 0) {
      written = static_cast<std::size_t>(n);
      counters_.tx_bytes += written;
      return IoStatus::Ok;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n == 0 || errno == EAGAIN || errno == EWOULDBLOCK) {
      ++counters_.tx_would_block;
      return IoStatus::WouldBlock;
    }
    last_errno_ = errno;
    ++counters_.tx_errors;
    return IoStatus::Error;
  }
}

IoStatus TermiosSerialPort::read(std::uint8_t* out, std::size_t capacity,
                                 SerialChunk& chunk) noexcept {
  chunk = {};
  if (fd_ < 0) {
    ++counters_.rx_errors;
    return IoStatus::Error;
  }
  if (capacity == 0) return IoStatus::WouldBlock;
  for (;;) {
    const ssize_t n = ::read(fd_, out, capacity);
    if (n > 0) {
      timespec ts{};
      clock_gettime(CLOCK_MONOTONIC, &ts);
      chunk.bytes = static_cast<std::size_t>(n);
      chunk.timestamp_ns = static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ULL +
                           static_cast<std::uint64_t>(ts.tv_nsec);
      counters_.rx_bytes += chunk.bytes;
      return IoStatus::Ok;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return IoStatus::WouldBlock;
    // n == 0 on a non-blocking tty with VMIN=0 means "no data", except after a hang-up, where
    // Linux returns EIO (pty) — so 0 is WouldBlock and EIO is the error.
    if (n == 0) return IoStatus::WouldBlock;
    last_errno_ = errno;
    ++counters_.rx_errors;
    return IoStatus::Error;
  }
}

IoStatus open_pty_pair(int& master_fd, int& slave_fd, char* slave_name,
                       std::size_t slave_name_len) noexcept {
  master_fd = -1;
  slave_fd = -1;
  int m = -1;
  int s = -1;
  char name[128] = {};
  termios t{};
  cfmakeraw(&t);
  if (openpty(&m, &s, name, &t, nullptr) < 0) return IoStatus::Error;
  const int fds[2] = {m, s};
  for (int fd : fds) {
    const int fl = fcntl(fd, F_GETFL);
    if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0 || fcntl(fd, F_SETFD, FD_CLOEXEC) < 0) {
      ::close(m);
      ::close(s);
      return IoStatus::Error;
    }
  }
  if (slave_name != nullptr && slave_name_len > 0) {
    std::strncpy(slave_name, name, slave_name_len - 1);
    slave_name[slave_name_len - 1] = '\0';
  }
  master_fd = m;
  slave_fd = s;
  return IoStatus::Ok;
}

}  // namespace ogpoe::hal
