// The runtime's state machine: boot -> initialisation -> learning -> safe stop | fault.
//
//   Boot ──start──> Initialisation ──N_init samples + first model──> Learning
//   Boot ──resumed from checkpoint──────────────────────────────────> Learning
//   Boot | Initialisation | Learning ──stop request / signal / end──> SafeStop
//   any state except Fault ──fault reason──> Fault (latched: nothing leaves Fault)
//   Learning ──tracker lost (tracker_loss = hold)──> TrackerHold ──fresh frames──> Learning
//   TrackerHold ──stop──> SafeStop;  TrackerHold ──hold timeout / fault──> Fault
//
// Every transition is explicit, carries a reason, and is recorded (tick, time) in a fixed-size
// history. The RT thread is the only writer; state() and the counters may be read from any thread.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace ogpoe::runtime {

// Appended values keep the numbers the telemetry files carry.
enum class RunState : std::uint8_t { Boot, Initialisation, Learning, SafeStop, Fault, TrackerHold };

enum class Reason : std::uint8_t {
  None,
  Started,
  ResumedFromCheckpoint,
  InitComplete,
  OperatorStop,
  Signal,
  EndOfRun,
  // faults
  NonFiniteCommand,
  CommandOutOfLimits,
  RateLimitExceeded,
  TrackerStale,
  JointStateStale,
  IoError,
  NoModelAfterInit,
  TooManyOverruns,
  // not faults (appended: telemetry numbers stay)
  TrackerLost,       ///< Learning -> TrackerHold: no fresh tracker frame (tracker_loss = hold)
  TrackerRecovered,  ///< TrackerHold -> Learning: fresh frames again
  // a fault (appended)
  ModelStale,  ///< a complete batch waited longer than max_model_lag_ms for its model
};

constexpr bool is_fault(Reason r) noexcept {
  return (r >= Reason::NonFiniteCommand && r <= Reason::TooManyOverruns) || r == Reason::ModelStale;
}

constexpr const char* to_string(RunState s) noexcept {
  switch (s) {
    case RunState::Boot:
      return "boot";
    case RunState::Initialisation:
      return "initialisation";
    case RunState::Learning:
      return "learning";
    case RunState::SafeStop:
      return "safe-stop";
    case RunState::Fault:
      return "fault";
    case RunState::TrackerHold:
      return "tracker-hold";
  }
  return "?";
}

constexpr const char* to_string(Reason r) noexcept {
  switch (r) {
    case Reason::None:
      return "none";
    case Reason::Started:
      return "started";
    case Reason::ResumedFromCheckpoint:
      return "resumed from checkpoint";
    case Reason::InitComplete:
      return "initialisation complete";
    case Reason::OperatorStop:
      return "operator stop request";
    case Reason::Signal:
      return "SIGINT/SIGTERM";
    case Reason::EndOfRun:
      return "end of run";
    case Reason::NonFiniteCommand:
      return "non-finite command";
    case Reason::CommandOutOfLimits:
      return "command outside joint limits";
    case Reason::RateLimitExceeded:
      return "command rate limit exceeded";
    case Reason::TrackerStale:
      return "tracker sample stale";
    case Reason::JointStateStale:
      return "joint state stale";
    case Reason::IoError:
      return "I/O error";
    case Reason::NoModelAfterInit:
      return "no model after initialisation";
    case Reason::TooManyOverruns:
      return "too many consecutive overruns";
    case Reason::TrackerLost:
      return "tracker lost (holding)";
    case Reason::TrackerRecovered:
      return "tracker recovered";
    case Reason::ModelStale:
      return "model lags the samples (max_model_lag_ms)";
  }
  return "?";
}

struct Transition {
  std::uint64_t tick;
  std::int64_t time_ns;
  RunState from;
  RunState to;
  Reason reason;
};

class StateMachine {
 public:
  static constexpr std::size_t kHistory = 16;

  RunState state() const noexcept { return state_.load(std::memory_order_acquire); }
  /// The reason of the last transition into SafeStop or Fault (None otherwise).
  Reason stop_reason() const noexcept { return stop_reason_.load(std::memory_order_acquire); }
  /// The reason of the newest transition (e.g. TrackerLost while in TrackerHold).
  Reason last_reason() const noexcept { return last_reason_.load(std::memory_order_acquire); }
  bool terminal() const noexcept {
    const RunState s = state();
    return s == RunState::SafeStop || s == RunState::Fault;
  }

  /// Boot -> Initialisation (Started) or Boot -> Learning (ResumedFromCheckpoint).
  bool start(bool resumed, std::uint64_t tick, std::int64_t t_ns) noexcept {
    if (state() != RunState::Boot) return false;
    return go(resumed ? RunState::Learning : RunState::Initialisation,
              resumed ? Reason::ResumedFromCheckpoint : Reason::Started, tick, t_ns);
  }
  /// Initialisation -> Learning.
  bool init_complete(std::uint64_t tick, std::int64_t t_ns) noexcept {
    if (state() != RunState::Initialisation) return false;
    return go(RunState::Learning, Reason::InitComplete, tick, t_ns);
  }
  /// Learning -> TrackerHold (TrackerLost): hold position until the tracker is back.
  bool tracker_hold(std::uint64_t tick, std::int64_t t_ns) noexcept {
    if (state() != RunState::Learning) return false;
    return go(RunState::TrackerHold, Reason::TrackerLost, tick, t_ns);
  }
  /// TrackerHold -> Learning (TrackerRecovered).
  bool tracker_recovered(std::uint64_t tick, std::int64_t t_ns) noexcept {
    if (state() != RunState::TrackerHold) return false;
    return go(RunState::Learning, Reason::TrackerRecovered, tick, t_ns);
  }
  /// Boot | Initialisation | Learning | TrackerHold -> SafeStop with a non-fault reason.
  bool safe_stop(Reason r, std::uint64_t tick, std::int64_t t_ns) noexcept {
    if (is_fault(r) || terminal()) return false;
    return go(RunState::SafeStop, r, tick, t_ns);
  }
  /// Any state except Fault -> Fault (latched). The first fault reason is kept.
  bool fault(Reason r, std::uint64_t tick, std::int64_t t_ns) noexcept {
    if (!is_fault(r) || state() == RunState::Fault) return false;
    return go(RunState::Fault, r, tick, t_ns);
  }

  std::uint64_t transitions() const noexcept { return count_.load(std::memory_order_acquire); }
  /// The i-th most recent transition (0 = newest); only meaningful for i < min(transitions,
  /// kHistory). Reader threads may see a transition being written; use it from the RT thread or
  /// after it ended.
  const Transition& recent(std::size_t i) const noexcept {
    const std::uint64_t n = count_.load(std::memory_order_acquire);
    return history_[(n - 1 - i) % kHistory];
  }

 private:
  bool go(RunState to, Reason r, std::uint64_t tick, std::int64_t t_ns) noexcept {
    const std::uint64_t n = count_.load(std::memory_order_relaxed);
    history_[n % kHistory] = Transition{tick, t_ns, state(), to, r};
    if (to == RunState::SafeStop || to == RunState::Fault)
      stop_reason_.store(r, std::memory_order_release);
    last_reason_.store(r, std::memory_order_release);
    state_.store(to, std::memory_order_release);
    count_.store(n + 1, std::memory_order_release);
    return true;
  }

  std::atomic<RunState> state_{RunState::Boot};
  std::atomic<Reason> stop_reason_{Reason::None};
  std::atomic<Reason> last_reason_{Reason::None};
  std::atomic<std::uint64_t> count_{0};
  std::array<Transition, kHistory> history_{};
};

}  // namespace ogpoe::runtime
