#include "ogpoe/hal/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "ogpoe/hal/can_error.hpp"

namespace ogpoe::hal {

namespace {
std::uint64_t to_ns(const timespec& ts) noexcept {
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec);
}
std::uint64_t mono_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return to_ns(ts);
}
}  // namespace

SocketCanBus::~SocketCanBus() {
  close();
}

void SocketCanBus::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

IoStatus SocketCanBus::init(const SocketCanConfig& config) noexcept {
  close();
  status_ = {};
  if (config.interface == nullptr || std::strlen(config.interface) >= IFNAMSIZ ||
      config.filter_count > kMaxFilters || (config.filter_count > 0 && config.filters == nullptr)) {
    last_errno_ = EINVAL;
    return IoStatus::Error;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    last_errno_ = errno;
    return IoStatus::Error;
  }
  auto fail = [&]() noexcept {
    last_errno_ = errno;
    ::close(fd);
    return IoStatus::Error;
  };

  ifreq ifr{};
  std::strncpy(ifr.ifr_name, config.interface, IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return fail();

  if (config.filter_count > 0) {
    can_filter f[kMaxFilters]{};
    for (std::size_t i = 0; i < config.filter_count; ++i) {
      const CanFilter& in = config.filters[i];
      f[i].can_id = in.extended ? ((in.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (in.id & CAN_SFF_MASK);
      f[i].can_mask = (in.extended ? (in.mask & CAN_EFF_MASK) : (in.mask & CAN_SFF_MASK)) |
                      CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, f,
                     static_cast<socklen_t>(sizeof(can_filter) * config.filter_count)) < 0)
      return fail();
  }
  if (config.error_frames) {
    const can_err_mask_t err_mask = CAN_ERR_MASK;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0)
      return fail();
  }
  const int own = config.receive_own ? 1 : 0;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof(own)) < 0) return fail();
  if (config.rcvbuf_bytes > 0) {
    // SO_RCVBUFFORCE needs CAP_NET_ADMIN; fall back to the capped SO_RCVBUF like candump.
    if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &config.rcvbuf_bytes, sizeof(int)) < 0 &&
        ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &config.rcvbuf_bytes, sizeof(int)) < 0)
      return fail();
  }
  const int on = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on)) < 0) return fail();

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) return fail();
  fd_ = fd;
  last_errno_ = 0;
  return IoStatus::Ok;
}

IoStatus SocketCanBus::send(const CanFrame& frame) noexcept {
  if (fd_ < 0 || frame.len > CanFrame::kMaxDataLen) {
    ++counters_.tx_errors;
    return IoStatus::Error;
  }
  if (status_.state == CanBusState::BusOff) {
    ++counters_.tx_errors;
    return IoStatus::Error;
  }
  can_frame f{};
  f.can_id =
      frame.extended() ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  if (frame.rtr()) f.can_id |= CAN_RTR_FLAG;
  f.can_dlc = frame.len;
  std::memcpy(f.data, frame.data, frame.len);
  const ssize_t n = ::send(fd_, &f, sizeof(f), MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof(f))) {
    ++counters_.tx_frames;
    return IoStatus::Ok;
  }
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    ++counters_.tx_would_block;
    return IoStatus::WouldBlock;
  }
  last_errno_ = n < 0 ? errno : EIO;
  ++counters_.tx_errors;
  return IoStatus::Error;
}

IoStatus SocketCanBus::receive(CanFrame& out) noexcept {
  if (fd_ < 0) return IoStatus::Error;
  // Bounded: a flood of error frames or malformed reads cannot keep the RT thread here.
  for (int skipped = 0; skipped < 64; ++skipped) {
    can_frame f{};
    iovec iov{&f, sizeof(f)};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return IoStatus::WouldBlock;
      if (errno == EINTR) continue;
      last_errno_ = errno;
      ++counters_.rx_errors;
      return IoStatus::Error;
    }
    // Map the kernel's CLOCK_REALTIME stamp onto CLOCK_MONOTONIC (offset sampled now; an NTP
    // step between the edge and this read shifts it by the step, bounded by the queue delay).
    std::uint64_t ts_ns = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec kts{};
        std::memcpy(&kts, CMSG_DATA(c), sizeof(kts));
        timespec rt{};
        clock_gettime(CLOCK_REALTIME, &rt);
        const std::uint64_t mono = mono_now_ns();
        const std::uint64_t rt_ns = to_ns(rt);
        const std::uint64_t k_ns = to_ns(kts);
        const std::uint64_t age_ns = rt_ns > k_ns ? rt_ns - k_ns : 0;
        ts_ns = mono > age_ns ? mono - age_ns : 0;
      }
    }
    if (ts_ns == 0) ts_ns = mono_now_ns();
    if (n != static_cast<ssize_t>(sizeof(f)) || f.can_dlc > CAN_MAX_DLEN) {
      ++counters_.rx_errors;  // short read or CAN FD frame: not a classic frame
      continue;
    }
    if (f.can_id & CAN_ERR_FLAG) {
      decode_can_error_frame(f.can_id, f.data, f.can_dlc, ts_ns, status_, counters_);
      continue;
    }
    out = CanFrame{};
    out.flags = 0;
    if (f.can_id & CAN_EFF_FLAG) {
      out.flags |= CanFrame::kFlagExtended;
      out.id = f.can_id & CAN_EFF_MASK;
    } else {
      out.id = f.can_id & CAN_SFF_MASK;
    }
    if (f.can_id & CAN_RTR_FLAG) out.flags |= CanFrame::kFlagRtr;
    out.len = f.can_dlc;
    std::memcpy(out.data, f.data, f.can_dlc);
    out.timestamp_ns = ts_ns;
    ++counters_.rx_frames;
    return IoStatus::Ok;
  }
  return IoStatus::WouldBlock;  // only error/malformed frames so far; more on the next call
}

}  // namespace ogpoe::hal
