#include "ogpoe/runtime/operator_link.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace ogpoe::runtime {

namespace {

bool make_address(const std::string& path, sockaddr_un& addr, std::string& error) {
  std::memset(&addr, 0, sizeof(addr));
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(addr.sun_path)) {
    error = "operator socket path '" + path + "' is empty or too long";
    return false;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  return true;
}

std::string ms(std::int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", static_cast<double>(ns) / 1e6);
  return b;
}

std::string us(std::int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", static_cast<double>(ns) / 1000.0);
  return b;
}

}  // namespace

std::string format_status(const RuntimeStatus& s) {
  std::ostringstream o;
  const RunState state = s.machine.state();
  o << "state: " << to_string(state) << "\n";
  const Reason reason = s.machine.stop_reason();
  o << "reason: " << to_string(reason) << "\n";
  o << "last_transition: " << to_string(s.machine.last_reason()) << "\n";
  if (reason == Reason::IoError && s.io_fault[0] != '\0') o << "io_fault: " << s.io_fault << "\n";
  o << "ticks: " << s.ticks.load() << "\n";
  o << "overruns: " << s.overruns.load() << "\n";
  o << "io_errors: " << s.io_errors.load() << "\n";
  o << "samples_pushed: " << s.samples_pushed.load() << " (init " << s.init_samples.load() << ")\n";
  o << "samples_dropped: " << s.samples_dropped.load() << "\n";
  o << "telemetry_dropped: " << s.telemetry_dropped.load() << "\n";
  o << "saturated: " << s.saturated.load() << "  rate_limited: " << s.rate_limited.load() << "\n";
  o << "experts_K: " << s.experts.load() << "\n";
  o << "batches: " << s.batches.load() << "  train_failures: " << s.train_failures.load()
    << "  last_train_us: " << us(s.last_train_ns.load())
    << "  max_train_us: " << us(s.max_train_ns.load()) << "\n";
  o << "publishes: " << s.publishes.load() << "  superseded: " << s.superseded.load()
    << "  acquired_by_rt: " << s.snapshots_acquired.load() << "\n";
  o << "model_lag_ms: " << ms(s.model_lag_ns.load()) << "  max: " << ms(s.max_model_lag_ns.load())
    << "  (samples in model " << s.samples_in_model.load() << " of " << s.samples_pushed.load()
    << ")\n";
  const std::int64_t pub = s.last_publish_ns.load();
  if (pub == 0) {
    o << "model_age_s: none (no model yet)\n";
  } else {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    const std::int64_t now = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
    char b[32];
    std::snprintf(b, sizeof(b), "%.3f", static_cast<double>(now - pub) * 1e-9);
    o << "model_age_s: " << b << "\n";
  }
  o << "checkpoints: saved " << s.checkpoints_saved.load() << ", failed "
    << s.checkpoint_failures.load() << ", sequence " << s.checkpoint_sequence.load()
    << (s.resumed.load() ? " (resumed)" : "") << "\n";
  o << "stage            count      min_us    mean_us     p99_us     max_us    last_us\n";
  for (std::size_t i = 0; i < kStageCount; ++i) {
    const StageCounter& c = s.timing.stages[i];
    char line[160];
    std::snprintf(line, sizeof(line), "%-13s %8llu %10s %10s %10lld %10s %10s\n",
                  to_string(static_cast<Stage>(i)), static_cast<unsigned long long>(c.count()),
                  us(c.min_ns()).c_str(), us(static_cast<std::int64_t>(c.mean_ns())).c_str(),
                  static_cast<long long>(c.histogram().quantile_us(0.99)), us(c.max_ns()).c_str(),
                  us(c.last_ns()).c_str());
    o << line;
  }
  return o.str();
}

std::string format_histogram(const RuntimeStatus& s, const std::string& stage) {
  for (std::size_t i = 0; i < kStageCount; ++i) {
    if (stage != to_string(static_cast<Stage>(i))) continue;
    const DurationHistogram& h = s.timing.stages[i].histogram();
    std::ostringstream o;
    o << "histogram " << stage << " (bin lower edge us: count)\n";
    for (std::size_t b = 0; b < DurationHistogram::kBins; ++b)
      if (h.bin(b) != 0) o << DurationHistogram::bin_lower_us(b) << ": " << h.bin(b) << "\n";
    return o.str();
  }
  return {};
}

bool OperatorServer::open(const std::string& path, std::string& error) {
  sockaddr_un addr{};
  if (!make_address(path, addr, error)) return false;
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) {
    error = std::string("operator socket: ") + std::strerror(errno);
    return false;
  }
  ::unlink(path.c_str());
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0 ||
      ::listen(fd_, 4) != 0) {
    error = "operator socket '" + path + "': " + std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    return false;
  }
  path_ = path;
  return true;
}

std::string OperatorServer::handle(const std::string& request) {
  std::string req = request;
  while (!req.empty() && (req.back() == '\n' || req.back() == '\r' || req.back() == ' '))
    req.pop_back();
  if (req == "status") return format_status(status_);
  if (req == "stop") {
    status_.stop_requested.store(true);
    return "ok: safe stop requested\n";
  }
  if (req.rfind("hist ", 0) == 0) {
    const std::string h = format_histogram(status_, req.substr(5));
    if (!h.empty()) return h;
    return "error: unknown stage '" + req.substr(5) +
           "' (wake_latency, read, step, safety, write, cycle)\n";
  }
  return "error: unknown request '" + req + "' (status, stop, hist <stage>)\n";
}

void OperatorServer::serve(const std::atomic<bool>& quit) {
  while (fd_ >= 0 && !quit.load(std::memory_order_acquire)) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const int c = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) continue;
    // One short request line; a slow or silent client is given 500 ms.
    std::string req;
    char buf[256];
    for (int waited = 0; waited < 10 && req.find('\n') == std::string::npos;) {
      pollfd q{c, POLLIN, 0};
      if (::poll(&q, 1, 50) <= 0) {
        ++waited;
        continue;
      }
      const ssize_t n = ::read(c, buf, sizeof(buf));
      if (n <= 0) break;
      req.append(buf, static_cast<std::size_t>(n));
      if (req.size() > 1024) break;
    }
    const std::string reply = handle(req);
    std::size_t off = 0;
    while (off < reply.size()) {
      const ssize_t w = ::send(c, reply.data() + off, reply.size() - off, MSG_NOSIGNAL);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
    }
    ::close(c);
  }
}

void OperatorServer::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
    ::unlink(path_.c_str());
  }
}

bool operator_request(const std::string& path, const std::string& request, std::string& reply,
                      std::string& error) {
  sockaddr_un addr{};
  if (!make_address(path, addr, error)) return false;
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = std::string("socket: ") + std::strerror(errno);
    return false;
  }
  timeval tv{};
  tv.tv_sec = 2;  // a runtime that stopped serving must not hang the operator's terminal
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    error = "cannot connect to '" + path + "': " + std::strerror(errno) +
            " (is the runtime running with operator_socket set?)";
    ::close(fd);
    return false;
  }
  const std::string line = request + "\n";
  if (::send(fd, line.data(), line.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(line.size())) {
    error = std::string("send: ") + std::strerror(errno);
    ::close(fd);
    return false;
  }
  reply.clear();
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error = "no reply from '" + path + "': " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    if (n == 0) break;
    reply.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return true;
}

}  // namespace ogpoe::runtime
