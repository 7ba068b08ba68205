// The operator link: a Unix-domain stream socket served by a normal-priority thread. One request
// per connection, one line of text:
//   status        -> live state, stop/fault reason, counters, K, model age, timing summary
//   hist <stage>  -> the non-empty bins of one stage's histogram (wake_latency, read, step,
//                    safety, write, cycle)
//   stop          -> requests an orderly safe stop; replies "ok: safe stop requested"
// The server only reads RuntimeStatus atomics, so it never blocks the RT loop.
// runtime/tools/opview.cpp is the command-line client.
#pragma once

#include <atomic>
#include <string>

#include "ogpoe/runtime/runtime_status.hpp"

namespace ogpoe::runtime {

class OperatorServer {
 public:
  explicit OperatorServer(RuntimeStatus& status) noexcept : status_(status) {}
  ~OperatorServer() { close(); }
  OperatorServer(const OperatorServer&) = delete;
  OperatorServer& operator=(const OperatorServer&) = delete;

  /// Binds and listens on `path` (a stale socket file is replaced). False with `error`.
  bool open(const std::string& path, std::string& error);
  /// Serves requests until `quit` is set (polls it every 50 ms).
  void serve(const std::atomic<bool>& quit);
  /// Handles one request line and returns the reply (also used by tests without a socket).
  std::string handle(const std::string& request);
  void close();

 private:
  RuntimeStatus& status_;
  int fd_ = -1;
  std::string path_;
};

/// The status text (what `status` returns).
std::string format_status(const RuntimeStatus& status);
/// The histogram text of one stage; empty if `stage` names no stage.
std::string format_histogram(const RuntimeStatus& status, const std::string& stage);

/// Client: sends `request` to the socket at `path`, returns the whole reply. False with `error`.
bool operator_request(const std::string& path, const std::string& request, std::string& reply,
                      std::string& error);

}  // namespace ogpoe::runtime
