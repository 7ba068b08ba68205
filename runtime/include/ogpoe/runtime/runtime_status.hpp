// Everything the non-RT side (operator view, logs, tests) may observe about a running runtime.
// Writers: the RT loop (state machine, timing, loop counters) and the worker (model counters);
// each field has one writer. All fields are atomics: readers never block the writers.
#pragma once

#include <atomic>
#include <cstdint>

#include "ogpoe/runtime/state_machine.hpp"
#include "ogpoe/runtime/timing.hpp"

namespace ogpoe::runtime {

struct RuntimeStatus {
  StateMachine machine;
  LoopTiming timing;
  // RT loop
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<std::uint64_t> overruns{0};  ///< missed periods (skipped, never queued)
  std::atomic<std::uint64_t> samples_pushed{0};
  std::atomic<std::uint64_t> init_samples{0};
  std::atomic<std::uint64_t> snapshots_acquired{0};
  std::atomic<std::uint64_t> io_errors{0};
  std::atomic<std::uint64_t> telemetry_dropped{0};
  std::atomic<std::uint64_t> saturated{0};
  std::atomic<std::uint64_t> rate_limited{0};
  std::atomic<std::int64_t> loop_start_ns{0};
  std::atomic<std::int64_t> last_wake_ns{0};
  /// How long the oldest complete batch has waited for a model that contains it (0 = none
  /// waits), and the largest such wait of the run [ns, loop clock].
  std::atomic<std::int64_t> model_lag_ns{0};
  std::atomic<std::int64_t> max_model_lag_ns{0};
  // worker
  std::atomic<std::uint64_t> samples_dropped{0};  ///< sample ring overflow (drop-oldest)
  std::atomic<std::uint64_t> batches{0};
  /// Samples the worker has taken from the ring (trained on, successfully or not), and of those
  /// the ones the published model contains (updated at each publish): the RT loop's model-lag
  /// supervision compares them with samples_pushed.
  std::atomic<std::uint64_t> samples_consumed{0};
  std::atomic<std::uint64_t> samples_in_model{0};
  std::atomic<std::uint64_t> train_failures{0};
  std::atomic<std::uint64_t> publishes{0};
  std::atomic<std::uint64_t> superseded{0};
  std::atomic<int> experts{0};
  std::atomic<std::int64_t> last_publish_ns{0};  ///< worker clock; 0 = never
  std::atomic<std::int64_t> last_train_ns{0};    ///< duration of the last add_batch + export
  std::atomic<std::int64_t> max_train_ns{0};
  std::atomic<std::uint64_t> checkpoints_saved{0};
  std::atomic<std::uint64_t> checkpoint_failures{0};
  std::atomic<std::uint64_t> checkpoint_sequence{0};
  std::atomic<bool> resumed{false};
  /// The I/O fault's cause (RobotIo::describe_fault). Written once by the RT loop before it
  /// publishes Reason::IoError (the state machine's release store); read it only after seeing
  /// that reason.
  char io_fault[128] = {};
  // requests into the RT loop (any thread; async-signal-safe: lock-free atomics)
  std::atomic<bool> stop_requested{false};
};
static_assert(std::atomic<bool>::is_always_lock_free, "stop flags must be lock-free");

}  // namespace ogpoe::runtime
