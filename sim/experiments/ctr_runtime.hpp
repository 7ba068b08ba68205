// The CTR experiments through the real runtime (issue 9): ogpoe::runtime::Runtime<CtrLearner>
// with its RT loop at 1 kHz, the training worker and the snapshot triple buffer, over
// HalRobotIo: the CiA 402 master driving six simulated drives on the in-process CAN network and
// the NDI client reading the simulated Aurora-like tracker over a simulated serial line, whose
// sensor is the tip of sim/ctr's TrueRobot at the drives' positions.
//
// The runtime's initialisation state collects the 50 near-start samples (its InitMotion:
// +-2.5 mm, +-5 deg, the paper's protocol); then the application (TrajectoryApp, on the RT
// thread) walks the trajectory: for each point it predicts the tip with the analytical, learned
// and hybrid models, ramps the command there, holds until the drives have settled, takes the
// next tracker frame as the measurement (the sample the worker trains on) and waits for a
// snapshot that contains it before predicting the next point -- the paper's predict / move /
// measure / update cycle. Every cycle it also predicts the tip at the measured joints with both
// GP models (the 1 kHz prediction rate).
//
// Lock-step (default): everything on the calling thread in simulated time (runtime
// run_lockstep; the worker trains before each tick, the simulated devices advance with the
// loop's clock), deterministic. Real time (options.realtime): run_realtime's threads at 1 kHz
// wall clock (SCHED_FIFO when permitted), the simulated devices on their own 1 kHz thread.
#pragma once

#include "ctr_experiments.hpp"

namespace ogpoe::ctr::experiments {

Result run_free_space_runtime(const ExperimentOptions& o);
Result run_dynamic_load_runtime(const ExperimentOptions& o);

}  // namespace ogpoe::ctr::experiments
