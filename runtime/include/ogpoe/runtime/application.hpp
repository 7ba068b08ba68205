// What the application (the controller or experiment that uses the learned model) plugs into the
// RT loop, and the training sample the loop hands to the worker.
#pragma once

#include <cstdint>

#include "ogpoe/runtime/io.hpp"
#include "ogpoe/runtime/joint_history.hpp"
#include "ogpoe/runtime/spsc_ring.hpp"

namespace ogpoe::runtime {

/// One training sample: input x[D] and target y[R] (only the first D / R entries are used).
struct Sample {
  double x[kMaxJoints];
  double y[kMaxOutputs];
  std::int64_t t_ns;
};

/// RT loop -> worker. 1024 samples = 1 s at 1 kHz of buffering if the worker stalls.
using SampleRing = SpscRing<Sample, 1024>;

template <typename Snapshot>
struct StepInput {
  std::uint64_t tick;
  std::int64_t now_ns;
  const JointState& joints;
  const TrackerSample& tracker;
  bool new_tracker_frame;  ///< tracker.frame differs from the previous cycle's
  const Snapshot* model;   ///< newest model snapshot, nullptr before the first publish
  /// The recent valid joint states (nullptr: none kept, e.g. a test's hand-made input).
  const LoopJointHistory* joint_history = nullptr;
  /// The tracker's latency: its sample was measured at tracker.timestamp_ns - this.
  std::int64_t tracker_latency_ns = 0;
  /// How long the oldest complete batch of samples has waited for a model containing it
  /// (0 = the model is up to date with every complete batch): `model` is that much behind.
  std::int64_t model_lag_ns = 0;
};

struct StepOutput {
  JointCommand command;      ///< proposed command (the safety filter runs after this)
  double mean[kMaxOutputs];  ///< the prediction the application made this cycle (telemetry)
  double variance[kMaxOutputs];
  bool has_prediction;
  bool finished;  ///< true: the application is done -> orderly safe stop (EndOfRun)
};

/// The application's control step. Called on the RT thread in the Learning state: it must be
/// bounded, allocation-free and non-blocking.
template <typename Snapshot>
class Application {
 public:
  virtual ~Application() = default;
  /// Computes the proposed command (out.command is pre-filled with the previous accepted command).
  virtual void step(const StepInput<Snapshot>& in, StepOutput& out) noexcept = 0;
  /// Turns this cycle's measurement into a training sample; false = no sample this cycle.
  /// Default: x = the joint positions at the tracker's measurement time (timestamp - latency,
  /// interpolated in the joint history), y = tracker position, one sample per new tracker frame.
  /// No sample when that time is older than the history (nothing honest to pair it with).
  virtual bool make_sample(const StepInput<Snapshot>& in, int input_dim, int output_dim,
                           Sample& out) noexcept {
    if (!in.new_tracker_frame || !in.tracker.valid || !in.joints.valid) return false;
    const std::int64_t measured_ns = in.tracker.timestamp_ns - in.tracker_latency_ns;
    if (in.joint_history != nullptr) {
      if (!in.joint_history->at(measured_ns, input_dim, out.x)) return false;
    } else {
      for (int j = 0; j < input_dim; ++j) out.x[j] = in.joints.position[j];
    }
    for (int r = 0; r < output_dim; ++r) out.y[r] = in.tracker.position_m[r < 3 ? r : 2];
    out.t_ns = measured_ns;
    return true;
  }
  /// Same mapping, used for the initialisation samples (no model exists then).
  virtual bool make_init_sample(const JointState& joints, const TrackerSample& tracker,
                                int input_dim, int output_dim, Sample& out) noexcept {
    for (int j = 0; j < input_dim; ++j) out.x[j] = joints.position[j];
    for (int r = 0; r < output_dim; ++r) out.y[r] = tracker.position_m[r < 3 ? r : 2];
    out.t_ns = tracker.timestamp_ns;
    return true;
  }
};

}  // namespace ogpoe::runtime
