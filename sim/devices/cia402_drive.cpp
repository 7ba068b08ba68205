#include "ogpoe/sim/cia402_drive.hpp"

#include <cmath>

#include "ogpoe/hal/canopen/cia402_master.hpp"

namespace ogpoe::sim {

namespace co = hal::canopen;
using co::Cia402State;
using co::NmtState;

namespace {
constexpr std::uint32_t kDeviceTypeServo = 0x00020192;  // CiA 402 profile, servo drive
constexpr std::uint32_t kAbortMappingTooLong = 0x06040042;
constexpr std::uint32_t kAbortCannotMap = 0x06040041;
constexpr std::uint16_t kEmcyFollowingError = 0x8611;
}  // namespace

void SimCia402Drive::configure(const DriveParams& p) noexcept {
  p_ = p;
  position_counts_ = static_cast<double>(p.initial_position_counts);
  power_on();
}

void SimCia402Drive::power_on() noexcept {
  nmt_ = NmtState::BootUp;
  state_ = Cia402State::NotReadyToSwitchOn;
  boot_pending_ = true;
  heartbeat_ms_ = 0;
  cycle_period_us_ = 0;
  rpdo_type_ = 255;
  tpdo_type_ = 255;
  // Default mapping = the csp mapping; the master rewrites it anyway.
  rpdo_count_ = 2;
  tpdo_count_ = 2;
  rpdo_map_[0] = co::pdo_map_entry(co::kOdControlword, 0, 16);
  rpdo_map_[1] = co::pdo_map_entry(co::kOdTargetPosition, 0, 32);
  tpdo_map_[0] = co::pdo_map_entry(co::kOdStatusword, 0, 16);
  tpdo_map_[1] = co::pdo_map_entry(co::kOdPositionActual, 0, 32);
  sw_min_counts_ = 0;
  sw_max_counts_ = 0;  // min == max: software limits off (CiA 402 §6.2.4)
  following_window_counts_ = 0xFFFFFFFFU;
  mode_ = 0;
  error_code_ = 0;
  controlword_ = 0;
  latched_cw_ = 0;
  rpdo_pending_ = false;
  fault_reaction_ = false;
  emcy_pending_ = false;
  limit_active_ = false;
  following_error_ = false;
  target_counts_ = position_counts();
  latched_target_ = target_counts_;
}

std::int32_t SimCia402Drive::position_counts() const noexcept {
  return static_cast<std::int32_t>(std::lround(position_counts_));
}

std::uint16_t SimCia402Drive::statusword() const noexcept {
  std::uint16_t w = 0;
  switch (state_) {
    case Cia402State::NotReadyToSwitchOn:
    case Cia402State::Unknown:
      w = 0x0000;
      break;
    case Cia402State::SwitchOnDisabled:
      w = 0x0040;
      break;
    case Cia402State::ReadyToSwitchOn:
      w = 0x0021;
      break;
    case Cia402State::SwitchedOn:
      w = 0x0023 | co::sw::kVoltageEnabled;
      break;
    case Cia402State::OperationEnabled:
      w = 0x0027 | co::sw::kVoltageEnabled;
      if (mode_ == co::kModeCyclicSyncPosition) w |= co::sw::kTargetFollowed;
      break;
    case Cia402State::QuickStopActive:
      w = 0x0007 | co::sw::kVoltageEnabled;
      break;
    case Cia402State::FaultReactionActive:
      w = 0x000F;
      break;
    case Cia402State::Fault:
      w = 0x0008;
      break;
  }
  w |= co::sw::kRemote;
  if (limit_active_) w |= co::sw::kInternalLimit;
  if (following_error_) w |= co::sw::kFollowingError;
  return w;
}

void SimCia402Drive::emit(hal::CanBus& bus, const hal::CanFrame& f) noexcept {
  if (silent_) return;
  bus.send(f);  // a full TX queue loses the frame, as a real drive's would
}

void SimCia402Drive::enter_fault(std::uint16_t code, hal::CanBus* bus) noexcept {
  if (state_ == Cia402State::Fault || state_ == Cia402State::FaultReactionActive) return;
  state_ = Cia402State::FaultReactionActive;
  fault_reaction_ = true;
  error_code_ = code;
  if (bus != nullptr) {
    emit(*bus, co::make_emcy(p_.node_id, code, 0x01));
  } else {
    pending_emcy_ = code;
    emcy_pending_ = true;
  }
}

void SimCia402Drive::inject_fault(std::uint16_t emcy_code, bool persistent) noexcept {
  fault_persistent_ = persistent;
  enter_fault(emcy_code, nullptr);
}

bool SimCia402Drive::rpdo_valid() const noexcept {
  return rpdo_count_ == 2 && rpdo_map_[0] == co::pdo_map_entry(co::kOdControlword, 0, 16) &&
         rpdo_map_[1] == co::pdo_map_entry(co::kOdTargetPosition, 0, 32);
}

bool SimCia402Drive::tpdo_valid() const noexcept {
  return tpdo_count_ == 2 && tpdo_map_[0] == co::pdo_map_entry(co::kOdStatusword, 0, 16) &&
         tpdo_map_[1] == co::pdo_map_entry(co::kOdPositionActual, 0, 32);
}

void SimCia402Drive::apply_controlword(std::uint16_t cw) noexcept {
  const bool reset_edge = (cw & 0x80) != 0 && (controlword_ & 0x80) == 0;
  controlword_ = cw;
  switch (state_) {
    case Cia402State::Fault:
      if (reset_edge && !fault_persistent_) {
        state_ = Cia402State::SwitchOnDisabled;
        error_code_ = 0;
        following_error_ = false;
        pending_emcy_ = 0;  // EMCY "error reset"
        emcy_pending_ = true;
      }
      return;
    case Cia402State::FaultReactionActive:
    case Cia402State::NotReadyToSwitchOn:
    case Cia402State::Unknown:
      return;
    default:
      break;
  }
  if (cw & 0x80) return;  // fault reset outside Fault: no transition
  const Cia402State s = state_;
  if ((cw & 0x02) == 0) {  // disable voltage (transitions 7, 9, 10, 12)
    state_ = Cia402State::SwitchOnDisabled;
  } else if ((cw & 0x06) == 0x02) {  // quick stop (7, 10, 11)
    state_ = s == Cia402State::OperationEnabled ? Cia402State::QuickStopActive
                                                : Cia402State::SwitchOnDisabled;
  } else if ((cw & 0x07) == 0x06) {  // shutdown (2, 6, 8)
    if (s == Cia402State::SwitchOnDisabled || s == Cia402State::SwitchedOn ||
        s == Cia402State::OperationEnabled)
      state_ = Cia402State::ReadyToSwitchOn;
  } else if ((cw & 0x0F) == 0x07) {  // switch on (3) / disable operation (5)
    if (s == Cia402State::ReadyToSwitchOn || s == Cia402State::OperationEnabled)
      state_ = Cia402State::SwitchedOn;
  } else if ((cw & 0x0F) == 0x0F) {  // enable operation (4, 16)
    if (s == Cia402State::ReadyToSwitchOn) {
      state_ = Cia402State::SwitchedOn;
    } else if (s == Cia402State::SwitchedOn || s == Cia402State::QuickStopActive) {
      state_ = Cia402State::OperationEnabled;
      target_counts_ = position_counts();  // no jump on enable
    }
  }
}

std::uint32_t SimCia402Drive::sdo_read(std::uint16_t index, std::uint8_t sub, std::uint32_t& v,
                                       std::uint8_t& size) const noexcept {
  auto one = [&](std::uint32_t value, std::uint8_t sz) noexcept -> std::uint32_t {
    if (sub != 0) return co::sdo::kAbortNoSubindex;
    v = value;
    size = sz;
    return 0;
  };
  switch (index) {
    case 0x1000:
      return one(kDeviceTypeServo, 4);
    case co::kOdErrorRegister:
      return one(error_code_ != 0 ? 0x01U : 0x00U, 1);
    case co::kOdCommCyclePeriod:
      return one(cycle_period_us_, 4);
    case co::kOdHeartbeatProducer:
      return one(heartbeat_ms_, 2);
    case co::kOdRpdo1Comm:
    case co::kOdTpdo1Comm: {
      const bool r = index == co::kOdRpdo1Comm;
      if (sub == 0) {
        v = 2;
        size = 1;
      } else if (sub == 1) {
        v = (r ? co::kCobRpdo1Base : co::kCobTpdo1Base) + p_.node_id;
        size = 4;
      } else if (sub == 2) {
        v = r ? rpdo_type_ : tpdo_type_;
        size = 1;
      } else {
        return co::sdo::kAbortNoSubindex;
      }
      return 0;
    }
    case co::kOdRpdo1Map:
    case co::kOdTpdo1Map: {
      const bool r = index == co::kOdRpdo1Map;
      if (sub == 0) {
        v = r ? rpdo_count_ : tpdo_count_;
        size = 1;
      } else if (sub <= 2) {
        v = r ? rpdo_map_[sub - 1] : tpdo_map_[sub - 1];
        size = 4;
      } else {
        return co::sdo::kAbortNoSubindex;
      }
      return 0;
    }
    case co::kOdErrorCode:
      return one(error_code_, 2);
    case co::kOdControlword:
      return one(controlword_, 2);
    case co::kOdStatusword:
      return one(statusword(), 2);
    case co::kOdModesOfOperation:
    case co::kOdModesDisplay:
      return one(static_cast<std::uint8_t>(mode_), 1);
    case co::kOdPositionActual:
      return one(static_cast<std::uint32_t>(position_counts()), 4);
    case co::kOdFollowingErrorWindow:
      return one(following_window_counts_, 4);
    case co::kOdTargetPosition:
      return one(static_cast<std::uint32_t>(target_counts_), 4);
    case co::kOdSoftwareLimit:
      if (sub == 0) {
        v = 2;
        size = 1;
      } else if (sub == 1 || sub == 2) {
        v = static_cast<std::uint32_t>(sub == 1 ? sw_min_counts_ : sw_max_counts_);
        size = 4;
      } else {
        return co::sdo::kAbortNoSubindex;
      }
      return 0;
    default:
      return co::sdo::kAbortNoObject;
  }
}

std::uint32_t SimCia402Drive::sdo_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                        std::uint8_t size) noexcept {
  if (refuse_code_ != 0 && index == refuse_index_) return refuse_code_;
  std::uint32_t cur = 0;
  std::uint8_t obj_size = 0;
  const std::uint32_t exists = sdo_read(index, sub, cur, obj_size);
  if (exists != 0) return exists;
  if (size != 0 && size != obj_size) return co::sdo::kAbortLengthMismatch;
  switch (index) {
    case co::kOdCommCyclePeriod:
      cycle_period_us_ = value;
      return 0;
    case co::kOdHeartbeatProducer:
      heartbeat_ms_ = static_cast<std::uint16_t>(value);
      return 0;
    case co::kOdRpdo1Comm:
    case co::kOdTpdo1Comm: {
      if (sub != 2) return co::sdo::kAbortReadOnly;
      if (value > 240 && value != 254 && value != 255) return co::sdo::kAbortValueRange;
      (index == co::kOdRpdo1Comm ? rpdo_type_ : tpdo_type_) = static_cast<std::uint8_t>(value);
      return 0;
    }
    case co::kOdRpdo1Map:
    case co::kOdTpdo1Map: {
      const bool r = index == co::kOdRpdo1Map;
      std::uint8_t& count = r ? rpdo_count_ : tpdo_count_;
      std::uint32_t* map = r ? rpdo_map_ : tpdo_map_;
      if (sub == 0) {
        if (value > 2) return kAbortMappingTooLong;
        count = static_cast<std::uint8_t>(value);
        if (count == 2 && !(r ? rpdo_valid() : tpdo_valid())) {
          count = 0;
          return kAbortCannotMap;  // only the csp default mapping is implemented
        }
        return 0;
      }
      if (count != 0) return co::sdo::kAbortUnsupportedAccess;  // CiA 301: disable first
      map[sub - 1] = value;
      return 0;
    }
    case co::kOdControlword:
      apply_controlword(static_cast<std::uint16_t>(value));
      return 0;
    case co::kOdModesOfOperation: {
      const std::int8_t m = static_cast<std::int8_t>(value & 0xFF);
      if (m != co::kModeCyclicSyncPosition) return co::sdo::kAbortValueRange;
      mode_ = m;
      return 0;
    }
    case co::kOdFollowingErrorWindow:
      following_window_counts_ = value;
      return 0;
    case co::kOdTargetPosition:
      latched_target_ = static_cast<std::int32_t>(value);
      return 0;
    case co::kOdSoftwareLimit:
      if (sub == 0) return co::sdo::kAbortReadOnly;
      (sub == 1 ? sw_min_counts_ : sw_max_counts_) = static_cast<std::int32_t>(value);
      return 0;
    default:
      return co::sdo::kAbortReadOnly;
  }
}

void SimCia402Drive::on_sdo(const co::Message& m, hal::CanBus& bus) noexcept {
  const std::uint8_t id = p_.node_id;
  switch (m.sdo) {
    case co::SdoCommand::DownloadRequest: {
      const std::uint32_t abort = sdo_write(m.index, m.sub, m.value, m.size);
      ++sdo_writes_;
      emit(bus, abort == 0 ? co::make_sdo_download_ack(id, m.index, m.sub)
                           : co::make_sdo_abort(id, m.index, m.sub, abort, true));
      return;
    }
    case co::SdoCommand::UploadRequest: {
      std::uint32_t v = 0;
      std::uint8_t size = 0;
      const std::uint32_t abort = sdo_read(m.index, m.sub, v, size);
      emit(bus, abort == 0 ? co::make_sdo_upload_reply(id, m.index, m.sub, v, size)
                           : co::make_sdo_abort(id, m.index, m.sub, abort, true));
      return;
    }
    case co::SdoCommand::Abort:
      return;  // client aborted: nothing outstanding on an expedited server
    default:
      emit(bus, co::make_sdo_abort(id, m.index, m.sub, co::sdo::kAbortCommandInvalid, true));
      return;
  }
}

void SimCia402Drive::on_sync(std::uint64_t now_ns, hal::CanBus& bus) noexcept {
  double dt_s = cycle_period_us_ > 0 ? static_cast<double>(cycle_period_us_) * 1e-6
                                     : static_cast<double>(now_ns - last_sync_ns_) * 1e-9;
  if (last_sync_ns_ == 0 && cycle_period_us_ == 0) dt_s = 0.001;
  if (dt_s > 0.1) dt_s = 0.1;
  last_sync_ns_ = now_ns;
  ++syncs_;
  if (rpdo_pending_ && rpdo_type_ <= 240) {
    apply_controlword(latched_cw_);
    if (state_ == Cia402State::OperationEnabled) target_counts_ = latched_target_;
    rpdo_pending_ = false;
  }
  if (fault_reaction_) {
    fault_reaction_ = false;
    state_ = Cia402State::Fault;  // fault reaction done: brake engaged, power off
  }
  if (state_ == Cia402State::OperationEnabled && mode_ == co::kModeCyclicSyncPosition) {
    double tgt = static_cast<double>(target_counts_);
    const bool sw_on = sw_min_counts_ < sw_max_counts_;
    const double lo =
        sw_on && sw_min_counts_ > p_.hard_min_counts ? sw_min_counts_ : p_.hard_min_counts;
    const double hi =
        sw_on && sw_max_counts_ < p_.hard_max_counts ? sw_max_counts_ : p_.hard_max_counts;
    limit_active_ = tgt < lo || tgt > hi;
    if (tgt < lo) tgt = lo;
    if (tgt > hi) tgt = hi;
    const double alpha = p_.lag_tau_s > 0 ? 1.0 - std::exp(-dt_s / p_.lag_tau_s) : 1.0;
    double step = (tgt - position_counts_) * alpha;
    const double vmax = p_.max_velocity_counts_per_s * dt_s;
    if (step > vmax) step = vmax;
    if (step < -vmax) step = -vmax;
    position_counts_ += step;
    if (std::fabs(tgt - position_counts_) > static_cast<double>(following_window_counts_)) {
      following_error_ = true;
      enter_fault(kEmcyFollowingError, &bus);
    }
  } else if (state_ == Cia402State::QuickStopActive) {
    target_counts_ = position_counts();      // stopped on the quick-stop ramp
    state_ = Cia402State::SwitchOnDisabled;  // quick stop option code 2
  }
  if (tpdo_valid() && tpdo_type_ <= 240)
    emit(bus, co::make_tpdo1(p_.node_id, statusword(), position_counts()));
}

void SimCia402Drive::on_frame(const hal::CanFrame& f, std::uint64_t now_ns,
                              hal::CanBus& bus) noexcept {
  if (silent_ || boot_pending_) return;
  const co::Message m = co::decode(f);
  switch (m.kind) {
    case co::MessageKind::Nmt: {
      if (m.node_id != 0 && m.node_id != p_.node_id) return;
      const bool was_op = nmt_ == NmtState::Operational;
      switch (m.nmt_command) {
        case co::NmtCommand::Start:
          nmt_ = NmtState::Operational;
          break;
        case co::NmtCommand::Stop:
          nmt_ = NmtState::Stopped;
          break;
        case co::NmtCommand::EnterPreOperational:
          nmt_ = NmtState::PreOperational;
          break;
        case co::NmtCommand::ResetNode:
        case co::NmtCommand::ResetCommunication:
          power_on();
          return;
      }
      // Leaving operational = loss of the PDO connection: disable voltage (0x6007 option 2).
      if (was_op && nmt_ != NmtState::Operational && state_ != Cia402State::Fault &&
          state_ != Cia402State::FaultReactionActive)
        state_ = Cia402State::SwitchOnDisabled;
      return;
    }
    case co::MessageKind::Sync:
      if (emcy_pending_) {  // a real drive signals the fault before its next TPDO
        emcy_pending_ = false;
        emit(bus, co::make_emcy(p_.node_id, pending_emcy_, pending_emcy_ != 0 ? 0x01 : 0x00));
      }
      if (nmt_ == NmtState::Operational) on_sync(now_ns, bus);
      return;
    case co::MessageKind::Rpdo1:
      if (m.node_id != p_.node_id || nmt_ != NmtState::Operational || !rpdo_valid()) return;
      latched_cw_ = m.word;
      latched_target_ = m.position_counts;
      if (rpdo_type_ <= 240) {
        rpdo_pending_ = true;
      } else {  // event driven: act now
        apply_controlword(latched_cw_);
        if (state_ == Cia402State::OperationEnabled) target_counts_ = latched_target_;
      }
      return;
    case co::MessageKind::SdoRequest:
      if (m.node_id != p_.node_id || nmt_ == NmtState::Stopped) return;
      on_sdo(m, bus);
      return;
    default:
      return;
  }
}

void SimCia402Drive::tick(std::uint64_t now_ns, hal::CanBus& bus) noexcept {
  if (silent_) return;
  if (boot_pending_) {
    boot_pending_ = false;
    emit(bus, co::make_heartbeat(p_.node_id, NmtState::BootUp));
    nmt_ = NmtState::PreOperational;
    state_ = Cia402State::SwitchOnDisabled;  // transition 1: self-test passed
    last_heartbeat_ns_ = now_ns;
    return;
  }
  if (emcy_pending_) {
    emcy_pending_ = false;
    emit(bus, co::make_emcy(p_.node_id, pending_emcy_, pending_emcy_ != 0 ? 0x01 : 0x00));
  }
  if (heartbeat_ms_ != 0 &&
      now_ns - last_heartbeat_ns_ >= static_cast<std::uint64_t>(heartbeat_ms_) * 1000000ULL) {
    last_heartbeat_ns_ = now_ns;
    emit(bus, co::make_heartbeat(p_.node_id, nmt_));
  }
}

SimCia402Drive* SimDriveChain::add(const DriveParams& p) noexcept {
  if (count_ == kMax) return nullptr;
  SimCia402Drive& d = drives_[count_++];
  d = SimCia402Drive{};
  d.configure(p);
  return &d;
}

void SimDriveChain::add_ctr_drives(const std::int32_t* initial_counts) noexcept {
  for (std::size_t i = 0; i < co::kCtrJoints; ++i) {
    const co::JointScale& s = co::kCtrJointTable[i];
    DriveParams p{};
    p.node_id = s.node_id;
    p.initial_position_counts = initial_counts != nullptr ? initial_counts[i] : 0;
    // End stops just outside the software range.
    p.hard_min_counts = s.to_counts(s.min_unit) - 1000;
    p.hard_max_counts = s.to_counts(s.max_unit) + 1000;
    add(p);
  }
}

std::size_t SimDriveChain::poll(hal::CanBus& bus, std::uint64_t now_ns) noexcept {
  std::size_t n = 0;
  hal::CanFrame f{};
  while (n < 1024 && bus.receive(f) == hal::IoStatus::Ok) {
    ++n;
    for (std::size_t i = 0; i < count_; ++i) drives_[i].on_frame(f, now_ns, bus);
  }
  for (std::size_t i = 0; i < count_; ++i) drives_[i].tick(now_ns, bus);
  return n;
}

SimCia402Drive* SimDriveChain::by_node(std::uint8_t node_id) noexcept {
  for (std::size_t i = 0; i < count_; ++i)
    if (drives_[i].node_id() == node_id) return &drives_[i];
  return nullptr;
}

}  // namespace ogpoe::sim
