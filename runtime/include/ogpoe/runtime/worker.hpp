// The training worker: drains the RT loop's sample ring, forms batches (the first of N_init
// samples, then N_new), calls Learner::add_batch, exports the model into the snapshot triple
// buffer's back slot and publishes it; saves checkpoints periodically and at shutdown.
//
// Threads: run() is the trainer thread's body (kThreadTable: below the RT loop). step() is also
// callable synchronously, which is how lock-step mode trains "on each completed batch before the
// next tick". The batch buffers are allocated once in the constructor; step() allocates never
// (unless the learner does). Checkpointing allocates (file I/O) and never runs on the RT thread.
#pragma once

#include <time.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "ogpoe/runtime/application.hpp"
#include "ogpoe/runtime/checkpoint.hpp"
#include "ogpoe/runtime/clock.hpp"
#include "ogpoe/runtime/learner.hpp"
#include "ogpoe/runtime/runtime_status.hpp"
#include "ogpoe/runtime/snapshot_buffer.hpp"

namespace ogpoe::runtime {

struct WorkerConfig {
  int n_init = 50;
  int n_new = 10;
  bool first_batch_is_init = true;      ///< false after resuming from a checkpoint
  double checkpoint_period_s = 60.0;    ///< <= 0: only at shutdown
  std::int64_t idle_sleep_ns = 200000;  ///< [0, 1 s]; outside is clamped
};

template <typename L>
class TrainingWorker {
 public:
  static_assert(check_learner<L>());
  using Snapshot = typename L::Snapshot;
  static constexpr int kD = L::kInputDim;
  static constexpr int kR = L::kOutputDim;

  /// `clock` stamps publishes (model age); durations always use CLOCK_MONOTONIC.
  TrainingWorker(L& learner, SampleRing& samples, SnapshotBuffer<Snapshot>& snapshots,
                 RuntimeStatus& status, LoopClock& clock, const WorkerConfig& cfg,
                 CheckpointStore* checkpoints = nullptr, std::uint64_t checkpoint_sequence = 0)
      : learner_(learner),
        samples_(samples),
        snapshots_(snapshots),
        status_(status),
        clock_(clock),
        cfg_(cfg),
        store_(checkpoints),
        sequence_(checkpoint_sequence),
        capacity_(cfg.n_init > cfg.n_new ? cfg.n_init : cfg.n_new),
        inputs_(static_cast<std::size_t>(capacity_ * kD)),
        targets_(static_cast<std::size_t>(capacity_ * kR)) {
    target_ = cfg.first_batch_is_init ? cfg.n_init : cfg.n_new;
  }

  /// Exports and publishes the learner's current model (after resuming from a checkpoint).
  void publish_current() noexcept {
    learner_.export_snapshot(snapshots_.back());
    snapshots_.publish();
    note_publish();
  }

  /// Drains the ring; trains and publishes once per completed batch. Returns batches trained.
  int step() noexcept {
    int trained = 0;
    Sample s;
    while (samples_.pop(s)) {
      for (int d = 0; d < kD; ++d) inputs_[static_cast<std::size_t>(fill_ * kD + d)] = s.x[d];
      for (int r = 0; r < kR; ++r) targets_[static_cast<std::size_t>(fill_ * kR + r)] = s.y[r];
      if (++fill_ < target_) continue;
      train(fill_);
      fill_ = 0;
      target_ = cfg_.n_new;
      ++trained;
    }
    status_.samples_dropped.store(samples_.dropped(), std::memory_order_relaxed);
    return trained;
  }

  /// Saves a checkpoint now (no-op without a store). False on failure (counted). Never throws:
  /// it runs on the trainer thread, where an escaping std::bad_alloc would std::terminate the
  /// whole process -- the RT loop included, mid-motion, with no hold.
  bool checkpoint() noexcept {
    if (store_ == nullptr) return true;
    try {
      return save_checkpoint();
    } catch (...) {  // allocation (buffer, paths, report lines) or the learner's serialisation
      status_.checkpoint_failures.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
  }

 private:
  bool save_checkpoint() {
    const std::size_t need = learner_.serialized_size();
    if (buffer_.size() < need) buffer_.resize(need);
    const std::size_t n = learner_.serialize(buffer_.data(), buffer_.size());
    // Above every file in the directory, not just the one resumed from (a rejected file may
    // carry a higher number).
    const std::uint64_t next = std::max(sequence_ + 1, store_->next_sequence());
    const bool ok = n > 0 && store_->save(next, buffer_.data(), n);
    if (ok) {
      sequence_ = next;
      status_.checkpoints_saved.fetch_add(1, std::memory_order_relaxed);
      status_.checkpoint_sequence.store(sequence_, std::memory_order_relaxed);
    } else {
      status_.checkpoint_failures.fetch_add(1, std::memory_order_relaxed);
    }
    return ok;
  }

 public:
  /// Trainer thread body: step, sleep briefly when idle, checkpoint when due; on `stop`, drain
  /// what is left and save a final checkpoint.
  void run(const std::atomic<bool>& stop) noexcept {
    std::int64_t last_ckpt = monotonic_ns();
    const auto period_ns = static_cast<std::int64_t>(cfg_.checkpoint_period_s * 1e9);
    const timespec idle = idle_sleep(cfg_.idle_sleep_ns);
    while (!stop.load(std::memory_order_acquire)) {
      if (step() == 0) nanosleep(&idle, nullptr);
      if (period_ns > 0 && monotonic_ns() - last_ckpt >= period_ns) {
        checkpoint();
        last_ckpt = monotonic_ns();
      }
    }
    step();
    if (trained_any_ || status_.resumed.load()) checkpoint();
  }

  /// The idle sleep as a valid timespec: tv_nsec must stay below 1e9 (nanosleep fails with
  /// EINVAL otherwise, and the trainer would spin); negative means 0; capped at 1 s.
  static timespec idle_sleep(std::int64_t ns) noexcept {
    if (ns < 0) ns = 0;
    if (ns > 1000000000LL) ns = 1000000000LL;
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(ns / 1000000000LL);
    ts.tv_nsec = static_cast<long>(ns % 1000000000LL);
    return ts;
  }
  int pending() const noexcept { return fill_; }
  std::uint64_t sequence() const noexcept { return sequence_; }

 private:
  static std::int64_t monotonic_ns() noexcept {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
  }
  void train(int n) noexcept {
    const std::int64_t t0 = monotonic_ns();
    const Status s = learner_.add_batch(inputs_.data(), targets_.data(), n);
    const std::uint64_t consumed =
        status_.samples_consumed.load(std::memory_order_relaxed) + static_cast<std::uint64_t>(n);
    status_.samples_consumed.store(consumed, std::memory_order_relaxed);
    if (s != Status::Ok) status_.train_failures.fetch_add(1, std::memory_order_relaxed);
    // Not changed: the learner kept its previous model, nothing new to publish. Changed, even
    // partly (PartialUpdate: some experts failed and kept theirs), it must be published, or one
    // persistently failing expert would freeze the RT loop's model for ever.
    if (!model_changed(s)) return;
    learner_.export_snapshot(snapshots_.back());
    snapshots_.publish();
    status_.samples_in_model.store(consumed, std::memory_order_release);
    trained_any_ = true;
    const std::int64_t dt = monotonic_ns() - t0;
    status_.last_train_ns.store(dt, std::memory_order_relaxed);
    if (dt > status_.max_train_ns.load(std::memory_order_relaxed))
      status_.max_train_ns.store(dt, std::memory_order_relaxed);
    status_.batches.fetch_add(1, std::memory_order_relaxed);
    note_publish();
  }
  void note_publish() noexcept {
    status_.publishes.store(snapshots_.published(), std::memory_order_relaxed);
    status_.superseded.store(snapshots_.superseded(), std::memory_order_relaxed);
    status_.experts.store(learner_.experts(), std::memory_order_relaxed);
    status_.last_publish_ns.store(clock_.now_ns(), std::memory_order_relaxed);
  }

  L& learner_;
  SampleRing& samples_;
  SnapshotBuffer<Snapshot>& snapshots_;
  RuntimeStatus& status_;
  LoopClock& clock_;
  WorkerConfig cfg_;
  CheckpointStore* store_;
  std::uint64_t sequence_;
  int capacity_;
  std::vector<double> inputs_;
  std::vector<double> targets_;
  std::vector<std::uint8_t> buffer_;
  int fill_ = 0;
  int target_ = 0;
  bool trained_any_ = false;
};

}  // namespace ogpoe::runtime
