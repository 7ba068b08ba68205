// RobotIo over the HAL: the CiA 402 master (six drives on a CanBus) and the NDI tracker client
// (on a SerialPort). One RT cycle = read (tracker poll, latest joint positions from the TPDOs) and
// write (targets into the RPDOs, then the master's cycle: SYNC, RPDOs, frame processing), so the
// loop period must equal the master's SYNC period.
//
// Faults: a master in Faulted (bus-off, heartbeat/PDO timeout, drive fault, ...) or a tracker in
// Error makes read()/write() return IoResult::Error, which the RT loop turns into an I/O fault
// (hold + latched); the HAL's own cause stays readable in master().fault() / tracker().error().
// A missing or out-of-volume tool just delivers no new sample; the loop's stale-tracker check
// decides when that becomes a fault.
// RT-safe after bring_up(): non-blocking, allocates never.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "ogpoe/hal/canopen/cia402_master.hpp"
#include "ogpoe/hal/clock.hpp"
#include "ogpoe/hal/ndi/tracker_client.hpp"
#include "ogpoe/runtime/io.hpp"

namespace ogpoe::runtime {

class HalRobotIo final : public RobotIo {
 public:
  /// `master` and `tracker` must already be init()-ed on their bus / port. `tool` selects the
  /// tracker handle used as the tip sensor.
  HalRobotIo(hal::canopen::Cia402Master& master, hal::ndi::NdiTrackerClient& tracker,
             std::size_t tool = 0) noexcept
      : master_(master), tracker_(tracker), tool_(tool) {}

  /// Init-only: starts both devices and runs their protocol cycles every period_ns until the
  /// drives are Operation Enabled, the tracker streams and a first valid sample arrived, or
  /// timeout_ns elapses. `step_world`, when given, is called after each cycle (simulation: poll
  /// the simulated devices and advance time); otherwise the call sleeps on `clock`.
  /// Returns true when ready.
  bool bring_up(hal::Clock& clock, std::uint64_t period_ns, std::uint64_t timeout_ns,
                void (*step_world)(void*) = nullptr, void* world = nullptr) noexcept {
    master_.start();
    tracker_.start();
    const std::uint64_t t0 = clock.now_ns();
    std::uint64_t next = t0;
    for (;;) {
      tracker_.poll();
      take_tracker_sample();
      master_.cycle();
      if (master_.running() && tracker_.tracking() && sample_.valid) {
        for (std::size_t j = 0; j < master_.joint_count(); ++j)
          master_.set_target(j, master_.joint(j).actual_unit);  // start by holding position
        return true;
      }
      if (master_.state() == hal::canopen::MasterState::Faulted ||
          tracker_.state() == hal::ndi::TrackerState::Error)
        return false;
      if (clock.now_ns() - t0 > timeout_ns) return false;
      next += period_ns;
      if (step_world != nullptr) {
        step_world(world);
      } else {
        clock.sleep_until_ns(next);
      }
    }
  }

  IoResult read(JointState& joints, TrackerSample& tracker) noexcept override {
    TrackerLink link = link_.load(std::memory_order_acquire);
    if (link == TrackerLink::ReleaseRequested) {  // hand the client and its port over
      link_.store(TrackerLink::Released, std::memory_order_release);
      link = TrackerLink::Released;
    }
    if (link == TrackerLink::Attached) {
      tracker_.poll();
      take_tracker_sample();
    }
    const std::size_t n = master_.joint_count();
    std::uint64_t oldest = 0;
    for (std::size_t j = 0; j < n && j < static_cast<std::size_t>(kMaxJoints); ++j) {
      const hal::canopen::JointStatus& s = master_.joint(j);
      joints.position[j] = s.actual_unit;
      if (j == 0 || s.last_tpdo_ns < oldest) oldest = s.last_tpdo_ns;
    }
    joints.timestamp_ns = static_cast<std::int64_t>(oldest);  // the stalest joint decides
    joints.valid = master_.running();
    tracker = sample_;
    if (master_.state() == hal::canopen::MasterState::Faulted) return IoResult::Error;
    // With recovery, a failed tracker only stops the samples (the loop's tracker_loss = hold
    // policy holds) until a non-RT thread has re-opened it.
    if (!recovery_ && link == TrackerLink::Attached &&
        tracker_.state() == hal::ndi::TrackerState::Error)
      return IoResult::Error;
    return IoResult::Ok;
  }

  IoResult write(const JointCommand& command) noexcept override {
    const std::size_t n = master_.joint_count();
    if (!command.no_target)  // no known safe target yet: service the bus, move nothing
      for (std::size_t j = 0; j < n && j < static_cast<std::size_t>(kMaxJoints); ++j)
        if (!master_.set_target(j, command.position[j])) ++rejected_targets_;
    master_.cycle();
    return master_.state() == hal::canopen::MasterState::Faulted ? IoResult::Error : IoResult::Ok;
  }

  /// The master's latched fault (cause, joint, EMCY code and text, bus state) or the tracker's.
  void describe_fault(char* out, std::size_t size) const noexcept override {
    namespace co = hal::canopen;
    if (size == 0) return;
    out[0] = '\0';
    if (master_.state() == co::MasterState::Faulted) {
      const co::MasterFault& f = master_.fault();
      std::snprintf(out, size, "drives: %s, joint %zu (%s), EMCY 0x%04X %s, bus %s",
                    co::to_string(f.cause), f.joint, master_.scale(f.joint).name, f.emcy_code,
                    f.emcy_code != 0 ? co::emcy_text(f.emcy_code) : "",
                    hal::to_string(f.bus.state));
    } else if (link_.load(std::memory_order_acquire) == TrackerLink::Attached &&
               tracker_.state() == hal::ndi::TrackerState::Error) {
      std::snprintf(out, size, "tracker: %s", hal::ndi::to_string(tracker_.error()));
    }
  }

  // Tracker recovery (ogpoe-robot's tracker supervisor). The client and its port belong to the
  // RT thread while Attached; a non-RT thread that wants to re-open them (the tracker was
  // unplugged, its process restarted) asks for them, waits until the RT thread has let go, and
  // gives them back when the client is started again:
  //   request_tracker_release(); while (!tracker_released()) wait;
  //   port.close(); port.init(...); client.init(...); client.start(); reattach_tracker();
  /// Init-only: a tracker in Error is no I/O fault (use with tracker_loss = hold).
  void set_tracker_recovery(bool on) noexcept { recovery_ = on; }
  void request_tracker_release() noexcept {
    TrackerLink expected = TrackerLink::Attached;
    link_.compare_exchange_strong(expected, TrackerLink::ReleaseRequested,
                                  std::memory_order_acq_rel);
  }
  bool tracker_released() const noexcept {
    return link_.load(std::memory_order_acquire) == TrackerLink::Released;
  }
  void reattach_tracker() noexcept {
    link_.store(TrackerLink::Attached, std::memory_order_release);
  }

  hal::canopen::Cia402Master& master() noexcept { return master_; }
  hal::ndi::NdiTrackerClient& tracker() noexcept { return tracker_; }
  /// set_target() refusals (not running) -- the safety filter already bounds the values.
  std::uint64_t rejected_targets() const noexcept { return rejected_targets_; }

 private:
  void take_tracker_sample() noexcept {
    hal::ndi::TrackerSample s;
    while (tracker_.take_sample(s, tool_)) {  // consumes: at most one new sample per call
      if (!s.valid || s.missing || s.out_of_volume) continue;
      for (int k = 0; k < 3; ++k) sample_.position_m[k] = s.position_m[k];
      sample_.timestamp_ns = static_cast<std::int64_t>(s.timestamp_ns);
      sample_.frame = s.frame_number;
      sample_.valid = true;
    }
  }

  enum class TrackerLink : std::uint8_t { Attached, ReleaseRequested, Released };

  hal::canopen::Cia402Master& master_;
  hal::ndi::NdiTrackerClient& tracker_;
  std::atomic<TrackerLink> link_{TrackerLink::Attached};
  bool recovery_ = false;
  std::size_t tool_;
  TrackerSample sample_{};
  std::uint64_t rejected_targets_ = 0;
};

}  // namespace ogpoe::runtime
