#include "ogpoe/hal/canopen/cia402_master.hpp"

#include <cmath>
#include <limits>

namespace ogpoe::hal::canopen {

namespace {
constexpr double kTwoPi = 6.283185307179586;
constexpr double kCountsPerRev = 8192.0;    // 2048-line encoder, quadrature x4
constexpr double kLeadScrewPitchM = 0.002;  // [m/rev]
constexpr double kGearRatio = 10.0;         // rotation gearhead
constexpr double kTranslationCountsPerM = kCountsPerRev / kLeadScrewPitchM;  // 4.096e6
constexpr double kRotationCountsPerRad = kCountsPerRev * kGearRatio / kTwoPi;
// Upper bound on frames drained per cycle: keeps cycle() O(1) even if the bus is flooded.
constexpr std::size_t kMaxFramesPerCycle = 256;
}  // namespace

// Joint order and conventions of sim/ctr (Rucker, Jones & Webster 2010, IEEE T-RO 26(5)):
// q = [beta_1, beta_2, beta_3, alpha_1, alpha_2, alpha_3]. beta_i <= 0 is the position of tube
// i's carriage behind the front plate, so the translation range is [-L_i, 0] with the tube
// lengths of that prototype (431, 332, 174 mm); rotations +-2 turns.
const JointScale kCtrJointTable[kCtrJoints] = {
    {"tube1_translation_m", 1, JointUnit::Metres, kTranslationCountsPerM, 0, -0.431, 0.0},
    {"tube2_translation_m", 2, JointUnit::Metres, kTranslationCountsPerM, 0, -0.332, 0.0},
    {"tube3_translation_m", 3, JointUnit::Metres, kTranslationCountsPerM, 0, -0.174, 0.0},
    {"tube1_rotation_rad", 4, JointUnit::Radians, kRotationCountsPerRad, 0, -2 * kTwoPi,
     2 * kTwoPi},
    {"tube2_rotation_rad", 5, JointUnit::Radians, kRotationCountsPerRad, 0, -2 * kTwoPi,
     2 * kTwoPi},
    {"tube3_rotation_rad", 6, JointUnit::Radians, kRotationCountsPerRad, 0, -2 * kTwoPi,
     2 * kTwoPi},
};

std::int32_t JointScale::to_counts(double position_unit) const noexcept {
  const double c =
      std::round(static_cast<double>(zero_offset_counts) + position_unit * counts_per_unit);
  constexpr double lo = static_cast<double>(std::numeric_limits<std::int32_t>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<std::int32_t>::max());
  if (!(c > lo)) return std::numeric_limits<std::int32_t>::min();  // also NaN
  if (c >= hi) return std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(c);
}

double JointScale::to_unit(std::int32_t counts) const noexcept {
  return (static_cast<double>(counts) - static_cast<double>(zero_offset_counts)) / counts_per_unit;
}

const char* to_string(MasterState s) noexcept {
  switch (s) {
    case MasterState::Idle:
      return "idle";
    case MasterState::Configuring:
      return "configuring";
    case MasterState::Starting:
      return "starting";
    case MasterState::Enabling:
      return "enabling";
    case MasterState::Running:
      return "running";
    case MasterState::Stopped:
      return "stopped";
    case MasterState::Faulted:
      return "faulted";
  }
  return "unknown";
}

const char* to_string(FaultCause c) noexcept {
  switch (c) {
    case FaultCause::None:
      return "none";
    case FaultCause::BusOff:
      return "bus-off";
    case FaultCause::BusError:
      return "bus error";
    case FaultCause::HeartbeatTimeout:
      return "heartbeat timeout";
    case FaultCause::NodeReset:
      return "node left operational";
    case FaultCause::PdoTimeout:
      return "TPDO timeout";
    case FaultCause::DriveFault:
      return "drive fault";
    case FaultCause::SdoAbort:
      return "SDO abort";
    case FaultCause::SdoTimeout:
      return "SDO timeout";
    case FaultCause::StateTimeout:
      return "state transition timeout";
    case FaultCause::ConfigMismatch:
      return "configuration mismatch";
    case FaultCause::BusErrorPassive:
      return "bus error-passive";
  }
  return "unknown";
}

bool Cia402Master::init(CanBus& bus, const Clock& clock, const MasterConfig& config) noexcept {
  if (config.joints == nullptr || config.joint_count == 0 || config.joint_count > kMaxJoints ||
      config.sync_period_us == 0)
    return false;
  for (std::size_t i = 0; i < config.joint_count; ++i) {
    const JointScale& s = config.joints[i];
    if (s.node_id == 0 || s.node_id > kMaxNodeId || !std::isfinite(s.counts_per_unit) ||
        s.counts_per_unit == 0.0 || !std::isfinite(s.min_unit) || !std::isfinite(s.max_unit) ||
        s.min_unit > s.max_unit)
      return false;
    for (std::size_t k = 0; k < i; ++k)
      if (config.joints[k].node_id == s.node_id) return false;
  }
  bus_ = &bus;
  clock_ = &clock;
  config_ = config;
  state_ = MasterState::Idle;
  fault_ = {};
  counters_ = {};
  for (std::size_t j = 0; j < kMaxJoints; ++j) joints_[j] = {};
  for (std::size_t j = 0; j < config_.joint_count; ++j) build_sdo_plan(j);
  return true;
}

void Cia402Master::build_sdo_plan(std::size_t j) noexcept {
  const JointScale& s = config_.joints[j];
  std::int32_t lo = s.to_counts(s.min_unit);
  std::int32_t hi = s.to_counts(s.max_unit);
  if (lo > hi) {
    const std::int32_t t = lo;
    lo = hi;
    hi = t;
  }
  const SdoStep steps[] = {
      {false, kOdHeartbeatProducer, 0, 2, config_.heartbeat_producer_ms},
      {false, kOdCommCyclePeriod, 0, 4, config_.sync_period_us},
      // RPDO1/TPDO1: synchronous (transmission type 1), CiA 402 csp default mapping.
      {false, kOdRpdo1Comm, 2, 1, 1},
      {false, kOdRpdo1Map, 0, 1, 0},
      {false, kOdRpdo1Map, 1, 4, pdo_map_entry(kOdControlword, 0, 16)},
      {false, kOdRpdo1Map, 2, 4, pdo_map_entry(kOdTargetPosition, 0, 32)},
      {false, kOdRpdo1Map, 0, 1, 2},
      {false, kOdTpdo1Comm, 2, 1, 1},
      {false, kOdTpdo1Map, 0, 1, 0},
      {false, kOdTpdo1Map, 1, 4, pdo_map_entry(kOdStatusword, 0, 16)},
      {false, kOdTpdo1Map, 2, 4, pdo_map_entry(kOdPositionActual, 0, 32)},
      {false, kOdTpdo1Map, 0, 1, 2},
      {false, kOdSoftwareLimit, 1, 4, static_cast<std::uint32_t>(lo)},
      {false, kOdSoftwareLimit, 2, 4, static_cast<std::uint32_t>(hi)},
      {false, kOdFollowingErrorWindow, 0, 4, config_.following_error_window_counts},
      {false, kOdModesOfOperation, 0, 1, static_cast<std::uint32_t>(kModeCyclicSyncPosition)},
      {true, kOdModesDisplay, 0, 1, static_cast<std::uint32_t>(kModeCyclicSyncPosition)},
  };
  static_assert(sizeof(steps) / sizeof(steps[0]) <= kMaxSdoSteps, "SDO plan too long");
  plan_len_[j] = sizeof(steps) / sizeof(steps[0]);
  for (std::size_t i = 0; i < plan_len_[j]; ++i) plan_[j][i] = steps[i];
}

std::size_t Cia402Master::joint_of(std::uint8_t node_id) const noexcept {
  for (std::size_t j = 0; j < config_.joint_count; ++j)
    if (config_.joints[j].node_id == node_id) return j;
  return kMaxJoints;
}

bool Cia402Master::send(const CanFrame& f) noexcept {
  const IoStatus st = bus_->send(f);
  if (st == IoStatus::Ok) return true;
  if (st == IoStatus::WouldBlock) {
    ++counters_.tx_would_block;
    return false;
  }
  if (state_ != MasterState::Faulted && state_ != MasterState::Idle &&
      state_ != MasterState::Stopped) {
    const bool off = bus_->status().state == CanBusState::BusOff;
    enter_fault(off ? FaultCause::BusOff : FaultCause::BusError, 0, clock_->now_ns());
  }
  return false;
}

void Cia402Master::enter_fault(FaultCause cause, std::size_t joint, std::uint64_t now_ns) noexcept {
  if (state_ == MasterState::Faulted) return;  // keep the first cause
  fault_.cause = cause;
  fault_.joint = joint;
  fault_.emcy_code = joint < config_.joint_count ? joints_[joint].last_emcy_code : 0;
  fault_.bus = bus_->status();
  fault_.timestamp_ns = now_ns;
  state_ = MasterState::Faulted;
  ++counters_.faults;
}

void Cia402Master::start() noexcept {
  if (bus_ == nullptr) return;
  const std::uint64_t now = clock_->now_ns();
  fault_ = {};
  for (std::size_t j = 0; j < config_.joint_count; ++j) {
    joints_[j].configured = false;
    joints_[j].fault_resets = 0;
    joints_[j].nmt = NmtState::Unknown;
    sdo_[j] = {};
    state_entered_ns_[j] = now;
    last_state_[j] = Cia402State::Unknown;
    reset_sent_ns_[j] = 0;
  }
  phase_started_ns_ = now;
  state_ = MasterState::Configuring;
  send(make_nmt(NmtCommand::EnterPreOperational, 0));
}

void Cia402Master::stop() noexcept {
  if (bus_ == nullptr) return;
  for (std::size_t j = 0; j < config_.joint_count; ++j)
    send(make_rpdo1(config_.joints[j].node_id, cw::kShutdown, joints_[j].actual_counts));
  send(make_sync());
  send(make_nmt(NmtCommand::Stop, 0));
  state_ = MasterState::Stopped;
}

bool Cia402Master::set_target(std::size_t joint, double position_unit) noexcept {
  if (joint >= config_.joint_count) return false;
  const JointScale& s = config_.joints[joint];
  double p = position_unit;
  bool ok = std::isfinite(p);
  if (!ok) p = s.to_unit(joints_[joint].actual_counts);  // non-finite: hold position
  if (p < s.min_unit) {
    p = s.min_unit;
    ok = false;
  }
  if (p > s.max_unit) {
    p = s.max_unit;
    ok = false;
  }
  joints_[joint].target_counts = s.to_counts(p);
  joints_[joint].target_clamped = !ok;
  return ok;
}

void Cia402Master::handle(const CanFrame& f) noexcept {
  const Message m = decode(f);
  if (m.kind == MessageKind::Invalid) {
    ++counters_.invalid_frames;
    return;
  }
  const std::size_t j = joint_of(m.node_id);
  const std::uint64_t now = clock_->now_ns();
  switch (m.kind) {
    case MessageKind::Tpdo1:
      if (j >= kMaxJoints) break;
      joints_[j].statusword = m.word;
      joints_[j].state = decode_statusword(m.word);
      joints_[j].actual_counts = m.position_counts;
      joints_[j].actual_unit = config_.joints[j].to_unit(m.position_counts);
      joints_[j].last_tpdo_ns = f.timestamp_ns != 0 ? f.timestamp_ns : now;
      tpdo_seen_ns_[j] = now;
      ++counters_.tpdos_received;
      return;
    case MessageKind::Heartbeat:
      if (j >= kMaxJoints) break;
      joints_[j].nmt = m.nmt_state;
      joints_[j].last_heartbeat_ns = f.timestamp_ns != 0 ? f.timestamp_ns : now;
      heartbeat_seen_ns_[j] = now;
      ++counters_.heartbeats_received;
      return;
    case MessageKind::Emcy:
      if (j >= kMaxJoints) break;
      joints_[j].last_emcy_code = m.emcy_code;
      joints_[j].error_register = m.error_register;
      ++joints_[j].emcy_count;
      ++counters_.emcy_received;
      // The statusword may report the fault a frame before the EMCY arrives: complete the
      // latched cause with the first error code of the faulted joint.
      if (state_ == MasterState::Faulted && fault_.cause == FaultCause::DriveFault &&
          fault_.joint == j && fault_.emcy_code == 0 && m.emcy_code != 0)
        fault_.emcy_code = m.emcy_code;
      return;
    case MessageKind::SdoReply: {
      if (j >= kMaxJoints || !sdo_[j].waiting) break;
      SdoChannel& ch = sdo_[j];
      const SdoStep& st = plan_[j][ch.step];
      if (m.index != st.index || m.sub != st.sub) break;
      if (m.sdo == SdoCommand::Abort) {
        ch.waiting = false;
        if (state_ == MasterState::Configuring) {
          enter_fault(FaultCause::SdoAbort, j, now);
          fault_.sdo_abort_code = m.value;
        }
        return;
      }
      const bool expected_kind =
          st.upload ? m.sdo == SdoCommand::UploadReply : m.sdo == SdoCommand::DownloadAck;
      if (!expected_kind) break;
      if (st.upload) {
        const std::uint32_t mask = st.size >= 4 ? 0xFFFFFFFFU : ((1U << (8 * st.size)) - 1U);
        if ((m.value & mask) != (st.value & mask)) {
          ch.waiting = false;
          enter_fault(FaultCause::ConfigMismatch, j, now);
          return;
        }
      }
      ch.waiting = false;
      ch.tries = 0;
      ++ch.step;
      ++counters_.sdo_transfers;
      if (ch.step >= plan_len_[j]) joints_[j].configured = true;
      return;
    }
    default:
      break;
  }
  ++counters_.ignored_frames;
}

void Cia402Master::run_sdo(std::size_t j, std::uint64_t now_ns) noexcept {
  if (joints_[j].configured) return;
  SdoChannel& ch = sdo_[j];
  const std::uint8_t node = config_.joints[j].node_id;
  if (ch.waiting) {
    if (now_ns - ch.sent_ns < ms_to_ns(config_.sdo_timeout_ms)) return;
    if (ch.tries > config_.sdo_retries) {
      enter_fault(FaultCause::SdoTimeout, j, now_ns);
      return;
    }
    ++counters_.sdo_retries;
    ch.waiting = false;
  }
  const SdoStep& st = plan_[j][ch.step];
  const CanFrame f = st.upload ? make_sdo_upload_request(node, st.index, st.sub)
                               : make_sdo_download(node, st.index, st.sub, st.value, st.size);
  if (send(f)) {
    ch.waiting = true;
    ch.sent_ns = now_ns;
    ++ch.tries;
  }
}

void Cia402Master::cycle() noexcept {
  if (bus_ == nullptr) return;
  ++counters_.cycles;
  CanFrame f{};
  for (std::size_t n = 0; n < kMaxFramesPerCycle && bus_->receive(f) == IoStatus::Ok; ++n)
    handle(f);
  const std::uint64_t now = clock_->now_ns();
  const std::size_t nj = config_.joint_count;
  const bool active = state_ == MasterState::Configuring || state_ == MasterState::Starting ||
                      state_ == MasterState::Enabling || state_ == MasterState::Running;
  if (active && bus_->status().state == CanBusState::BusOff)
    enter_fault(FaultCause::BusOff, 0, now);
  // Error-passive: the controller can no longer signal errors it sees, frames may be lost
  // unnoticed by the other nodes; a motion controller stops rather than trust the bus.
  if (active && config_.fault_on_error_passive && bus_->status().state == CanBusState::ErrorPassive)
    enter_fault(FaultCause::BusErrorPassive, 0, now);

  // Supervision of running nodes (heartbeat consumer, NMT state, TPDO freshness).
  if (state_ == MasterState::Enabling || state_ == MasterState::Running) {
    for (std::size_t j = 0; j < nj; ++j) {
      if (now - heartbeat_seen_ns_[j] > ms_to_ns(config_.heartbeat_timeout_ms)) {
        enter_fault(FaultCause::HeartbeatTimeout, j, now);
      } else if (joints_[j].nmt != NmtState::Operational) {
        enter_fault(FaultCause::NodeReset, j, now);
      } else if (now - tpdo_seen_ns_[j] > ms_to_ns(config_.pdo_timeout_ms)) {
        enter_fault(FaultCause::PdoTimeout, j, now);
      }
    }
  }

  switch (state_) {
    case MasterState::Configuring: {
      bool all = true;
      for (std::size_t j = 0; j < nj && state_ == MasterState::Configuring; ++j) {
        run_sdo(j, now);
        all = all && joints_[j].configured;
      }
      if (state_ == MasterState::Configuring && all) {
        if (send(make_nmt(NmtCommand::Start, 0))) {
          state_ = MasterState::Starting;
          phase_started_ns_ = now;
        }
      }
      break;
    }
    case MasterState::Starting: {
      bool all = true;
      for (std::size_t j = 0; j < nj; ++j)
        all = all && joints_[j].nmt == NmtState::Operational &&
              tpdo_seen_ns_[j] > phase_started_ns_ && heartbeat_seen_ns_[j] > phase_started_ns_;
      if (all) {
        state_ = MasterState::Enabling;
        for (std::size_t j = 0; j < nj; ++j) {
          state_entered_ns_[j] = now;
          last_state_[j] = joints_[j].state;
          last_cw_[j] = cw::kDisableVoltage;
        }
      } else if (now - phase_started_ns_ > ms_to_ns(config_.state_timeout_ms)) {
        std::size_t bad = 0;
        for (std::size_t j = 0; j < nj; ++j)
          if (joints_[j].nmt != NmtState::Operational || tpdo_seen_ns_[j] <= phase_started_ns_) {
            bad = j;
            break;
          }
        enter_fault(FaultCause::StateTimeout, bad, now);
      }
      break;
    }
    case MasterState::Enabling: {
      bool all = true;
      for (std::size_t j = 0; j < nj && state_ == MasterState::Enabling; ++j) {
        JointStatus& js = joints_[j];
        if (js.state != last_state_[j]) {
          last_state_[j] = js.state;
          state_entered_ns_[j] = now;
        }
        js.target_counts = js.actual_counts;  // hold position until every drive is enabled
        std::uint16_t c = controlword_towards_enabled(js.state);
        if (js.state == Cia402State::Fault) {
          // Fault reset acts on the rising edge of bit 7: alternate 0x0000 / 0x0080.
          // After a reset, wait for a statusword produced after it (the TPDO path may lag
          // several cycles) before counting another attempt.
          const std::uint64_t holdoff_ns = 10ULL * config_.sync_period_us * 1000ULL;
          if (last_cw_[j] == cw::kFaultReset || now - reset_sent_ns_[j] < holdoff_ns) {
            c = cw::kDisableVoltage;
          } else if (js.fault_resets >= config_.max_fault_resets) {
            enter_fault(FaultCause::DriveFault, j, now);
            break;
          } else {
            ++js.fault_resets;
            reset_sent_ns_[j] = now;
            state_entered_ns_[j] = now;
          }
        }
        last_cw_[j] = c;
        all = all && js.state == Cia402State::OperationEnabled;
        if (js.state != Cia402State::OperationEnabled &&
            now - state_entered_ns_[j] > ms_to_ns(config_.state_timeout_ms))
          enter_fault(FaultCause::StateTimeout, j, now);
      }
      if (state_ == MasterState::Enabling && all) state_ = MasterState::Running;
      break;
    }
    case MasterState::Running:
      for (std::size_t j = 0; j < nj; ++j) {
        const Cia402State s = joints_[j].state;
        if (s != Cia402State::OperationEnabled) {
          enter_fault(FaultCause::DriveFault, j, now);
          break;
        }
        last_cw_[j] = cw::kEnableOperation;
      }
      break;
    case MasterState::Idle:
    case MasterState::Stopped:
    case MasterState::Faulted:
      break;
  }

  // Cyclic traffic: RPDO1 of every drive, then SYNC (drives latch RPDOs on the SYNC).
  if (state_ == MasterState::Enabling || state_ == MasterState::Running ||
      state_ == MasterState::Faulted || state_ == MasterState::Starting) {
    for (std::size_t j = 0; j < nj; ++j) {
      JointStatus& js = joints_[j];
      std::uint16_t c = last_cw_[j];
      if (state_ == MasterState::Faulted) {
        // Safe stop: quick stop and hold the last measured position.
        c = cw::kQuickStop;
        js.target_counts = js.actual_counts;
      }
      if (state_ == MasterState::Starting) continue;  // no RPDO before the statusword is known
      if (send(make_rpdo1(config_.joints[j].node_id, c, js.target_counts))) ++counters_.rpdos_sent;
    }
    if (send(make_sync())) ++counters_.syncs_sent;
  }
}

}  // namespace ogpoe::hal::canopen
