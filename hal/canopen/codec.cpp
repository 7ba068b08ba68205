#include "ogpoe/hal/canopen/codec.hpp"

namespace ogpoe::hal::canopen {

namespace {
CanFrame frame(std::uint32_t id, std::uint8_t len) noexcept {
  CanFrame f{};
  f.id = id;
  f.len = len;
  return f;
}
void put_u16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
std::uint16_t get_u16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint8_t clamp_size(std::uint8_t s) noexcept {
  return s < 1 ? 1 : (s > 4 ? 4 : s);
}
Message invalid(const char* why) noexcept {
  Message m{};
  m.kind = MessageKind::Invalid;
  m.error = why;
  return m;
}
bool valid_nmt_command(std::uint8_t c) noexcept {
  return c == 0x01 || c == 0x02 || c == 0x80 || c == 0x81 || c == 0x82;
}
void decode_sdo_payload(const CanFrame& f, Message& m) noexcept {
  m.index = get_u16(&f.data[1]);
  m.sub = f.data[3];
  m.value = get_u32(&f.data[4]);
}
}  // namespace

const char* to_string(NmtState s) noexcept {
  switch (s) {
    case NmtState::BootUp:
      return "boot-up";
    case NmtState::Stopped:
      return "stopped";
    case NmtState::Operational:
      return "operational";
    case NmtState::PreOperational:
      return "pre-operational";
    case NmtState::Unknown:
      return "unknown";
  }
  return "unknown";
}

const char* to_string(Cia402State s) noexcept {
  switch (s) {
    case Cia402State::NotReadyToSwitchOn:
      return "not ready to switch on";
    case Cia402State::SwitchOnDisabled:
      return "switch on disabled";
    case Cia402State::ReadyToSwitchOn:
      return "ready to switch on";
    case Cia402State::SwitchedOn:
      return "switched on";
    case Cia402State::OperationEnabled:
      return "operation enabled";
    case Cia402State::QuickStopActive:
      return "quick stop active";
    case Cia402State::FaultReactionActive:
      return "fault reaction active";
    case Cia402State::Fault:
      return "fault";
    case Cia402State::Unknown:
      return "unknown";
  }
  return "unknown";
}

const char* to_string(MessageKind k) noexcept {
  switch (k) {
    case MessageKind::Invalid:
      return "invalid";
    case MessageKind::Nmt:
      return "NMT";
    case MessageKind::Sync:
      return "SYNC";
    case MessageKind::Emcy:
      return "EMCY";
    case MessageKind::Tpdo1:
      return "TPDO1";
    case MessageKind::Rpdo1:
      return "RPDO1";
    case MessageKind::SdoRequest:
      return "SDO-req";
    case MessageKind::SdoReply:
      return "SDO-rep";
    case MessageKind::Heartbeat:
      return "HB";
    case MessageKind::Other:
      return "other";
  }
  return "unknown";
}

std::uint16_t controlword_towards_enabled(Cia402State s) noexcept {
  switch (s) {
    case Cia402State::SwitchOnDisabled:
      return cw::kShutdown;
    case Cia402State::ReadyToSwitchOn:
      return cw::kSwitchOn;
    case Cia402State::SwitchedOn:
    case Cia402State::OperationEnabled:
      return cw::kEnableOperation;
    case Cia402State::QuickStopActive:
      return cw::kDisableVoltage;  // leave quick stop through switch on disabled
    case Cia402State::Fault:
      return cw::kFaultReset;
    case Cia402State::NotReadyToSwitchOn:
    case Cia402State::FaultReactionActive:
    case Cia402State::Unknown:
      return cw::kDisableVoltage;  // wait: the drive moves on by itself
  }
  return cw::kDisableVoltage;
}

CanFrame make_nmt(NmtCommand cmd, std::uint8_t node_id) noexcept {
  CanFrame f = frame(kCobNmt, 2);
  f.data[0] = static_cast<std::uint8_t>(cmd);
  f.data[1] = node_id;
  return f;
}

CanFrame make_sync() noexcept {
  return frame(kCobSync, 0);
}

CanFrame make_heartbeat(std::uint8_t node_id, NmtState state) noexcept {
  CanFrame f = frame(kCobHeartbeatBase + node_id, 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

CanFrame make_emcy(std::uint8_t node_id, std::uint16_t error_code, std::uint8_t error_register,
                   const std::uint8_t* vendor) noexcept {
  CanFrame f = frame(kCobEmcyBase + node_id, 8);
  put_u16(&f.data[0], error_code);
  f.data[2] = error_register;
  for (int i = 0; vendor != nullptr && i < 5; ++i) f.data[3 + i] = vendor[i];
  return f;
}

CanFrame make_sdo_download(std::uint8_t node_id, std::uint16_t index, std::uint8_t sub,
                           std::uint32_t value, std::uint8_t size_bytes) noexcept {
  const std::uint8_t s = clamp_size(size_bytes);
  CanFrame f = frame(kCobSdoRxBase + node_id, 8);
  f.data[0] = static_cast<std::uint8_t>(0x23 | ((4 - s) << 2));
  put_u16(&f.data[1], index);
  f.data[3] = sub;
  const std::uint32_t masked = s == 4 ? value : (value & ((1U << (8 * s)) - 1U));
  put_u32(&f.data[4], masked);
  return f;
}

CanFrame make_sdo_upload_request(std::uint8_t node_id, std::uint16_t index,
                                 std::uint8_t sub) noexcept {
  CanFrame f = frame(kCobSdoRxBase + node_id, 8);
  f.data[0] = 0x40;
  put_u16(&f.data[1], index);
  f.data[3] = sub;
  return f;
}

CanFrame make_sdo_download_ack(std::uint8_t node_id, std::uint16_t index,
                               std::uint8_t sub) noexcept {
  CanFrame f = frame(kCobSdoTxBase + node_id, 8);
  f.data[0] = 0x60;
  put_u16(&f.data[1], index);
  f.data[3] = sub;
  return f;
}

CanFrame make_sdo_upload_reply(std::uint8_t node_id, std::uint16_t index, std::uint8_t sub,
                               std::uint32_t value, std::uint8_t size_bytes) noexcept {
  const std::uint8_t s = clamp_size(size_bytes);
  CanFrame f = frame(kCobSdoTxBase + node_id, 8);
  f.data[0] = static_cast<std::uint8_t>(0x43 | ((4 - s) << 2));
  put_u16(&f.data[1], index);
  f.data[3] = sub;
  const std::uint32_t masked = s == 4 ? value : (value & ((1U << (8 * s)) - 1U));
  put_u32(&f.data[4], masked);
  return f;
}

CanFrame make_sdo_abort(std::uint8_t node_id, std::uint16_t index, std::uint8_t sub,
                        std::uint32_t abort_code, bool from_server) noexcept {
  CanFrame f = frame((from_server ? kCobSdoTxBase : kCobSdoRxBase) + node_id, 8);
  f.data[0] = 0x80;
  put_u16(&f.data[1], index);
  f.data[3] = sub;
  put_u32(&f.data[4], abort_code);
  return f;
}

CanFrame make_rpdo1(std::uint8_t node_id, std::uint16_t controlword,
                    std::int32_t target_position_counts) noexcept {
  CanFrame f = frame(kCobRpdo1Base + node_id, 6);
  put_u16(&f.data[0], controlword);
  put_u32(&f.data[2], static_cast<std::uint32_t>(target_position_counts));
  return f;
}

CanFrame make_tpdo1(std::uint8_t node_id, std::uint16_t statusword,
                    std::int32_t position_actual_counts) noexcept {
  CanFrame f = frame(kCobTpdo1Base + node_id, 6);
  put_u16(&f.data[0], statusword);
  put_u32(&f.data[2], static_cast<std::uint32_t>(position_actual_counts));
  return f;
}

Message decode(const CanFrame& f) noexcept {
  if (f.len > CanFrame::kMaxDataLen) return invalid("length > 8");
  if (f.extended()) return invalid("29-bit identifier");
  if (f.id > 0x7FF) return invalid("identifier > 11 bits");
  if (f.rtr()) return invalid("remote frame");
  const std::uint32_t id = f.id;
  Message m{};
  if (id == kCobNmt) {
    if (f.len != 2) return invalid("NMT length != 2");
    if (!valid_nmt_command(f.data[0])) return invalid("NMT command unknown");
    if (f.data[1] > kMaxNodeId) return invalid("NMT node id > 127");
    m.kind = MessageKind::Nmt;
    m.nmt_command = static_cast<NmtCommand>(f.data[0]);
    m.node_id = f.data[1];
    return m;
  }
  if (id == kCobSync) {
    if (f.len > 1) return invalid("SYNC length > 1");
    m.kind = MessageKind::Sync;
    m.sync_counter = f.len == 1 ? f.data[0] : 0;
    return m;
  }
  const std::uint32_t fn = id & 0x780;
  const std::uint8_t node = static_cast<std::uint8_t>(id & 0x7F);
  if (node == 0) {  // 0x100 TIME, 0x180/0x200/... + 0: not a node's COB-ID
    m.kind = MessageKind::Other;
    return m;
  }
  m.node_id = node;
  switch (fn) {
    case kCobEmcyBase:
      if (f.len != 8) return invalid("EMCY length != 8");
      m.kind = MessageKind::Emcy;
      m.emcy_code = get_u16(&f.data[0]);
      m.error_register = f.data[2];
      return m;
    case kCobTpdo1Base:
      if (f.len != 6) return invalid("TPDO1 length != 6");
      m.kind = MessageKind::Tpdo1;
      m.word = get_u16(&f.data[0]);
      m.position_counts = static_cast<std::int32_t>(get_u32(&f.data[2]));
      return m;
    case kCobRpdo1Base:
      if (f.len != 6) return invalid("RPDO1 length != 6");
      m.kind = MessageKind::Rpdo1;
      m.word = get_u16(&f.data[0]);
      m.position_counts = static_cast<std::int32_t>(get_u32(&f.data[2]));
      return m;
    case kCobSdoRxBase:
    case kCobSdoTxBase: {
      if (f.len != 8) return invalid("SDO length != 8");
      const bool request = fn == kCobSdoRxBase;
      m.kind = request ? MessageKind::SdoRequest : MessageKind::SdoReply;
      const std::uint8_t b0 = f.data[0];
      const std::uint8_t cs = static_cast<std::uint8_t>(b0 >> 5);
      decode_sdo_payload(f, m);
      if (cs == 4) {
        m.sdo = SdoCommand::Abort;
        return m;
      }
      const bool expedited = (b0 & 0x02) != 0;
      const bool sized = (b0 & 0x01) != 0;
      const std::uint8_t n = static_cast<std::uint8_t>((b0 >> 2) & 0x03);
      if (request && cs == 1) {
        m.sdo = expedited ? SdoCommand::DownloadRequest : SdoCommand::Segmented;
      } else if (request && cs == 2) {
        m.sdo = SdoCommand::UploadRequest;
        m.value = 0;
        return m;
      } else if (!request && cs == 3) {
        m.sdo = SdoCommand::DownloadAck;
        m.value = 0;
        return m;
      } else if (!request && cs == 2) {
        m.sdo = expedited ? SdoCommand::UploadReply : SdoCommand::Segmented;
      } else if (cs == 7) {
        return invalid("SDO command specifier 7");
      } else {
        m.sdo = SdoCommand::Segmented;
        return m;
      }
      if (m.sdo == SdoCommand::Segmented) return m;
      m.size = sized ? static_cast<std::uint8_t>(4 - n) : 0;
      if (m.size != 0 && m.size < 4) m.value &= (1U << (8 * m.size)) - 1U;
      return m;
    }
    case kCobHeartbeatBase:
      if (f.len != 1) return invalid("heartbeat length != 1");
      if (f.data[0] != 0x00 && f.data[0] != 0x04 && f.data[0] != 0x05 && f.data[0] != 0x7F)
        return invalid("heartbeat state unknown");
      m.kind = MessageKind::Heartbeat;
      m.nmt_state = static_cast<NmtState>(f.data[0]);
      return m;
    default:
      m.kind = MessageKind::Other;
      return m;
  }
}

const char* emcy_text(std::uint16_t code) noexcept {
  if (code == 0x0000) return "error reset / no error";
  switch (code & 0xFF00) {
    case 0x1000:
      return "generic error";
    case 0x2300:
      return "output current (overcurrent)";
    case 0x3100:
      return "mains voltage";
    case 0x3200:
      return "DC link voltage";
    case 0x4200:
      return "device temperature";
    case 0x5400:
      return "power section";
    case 0x7300:
      return "sensor (encoder)";
    case 0x8100:
      return "communication";
    case 0x8600:
      if (code == 0x8611) return "following error";
      if (code == 0x8612) return "reference limit";
      return "positioning controller";
    case 0x8700:
      return "sync controller";
    case 0xFF00:
      return "device specific";
    default:
      break;
  }
  switch (code & 0xF000) {
    case 0x2000:
      return "current";
    case 0x3000:
      return "voltage";
    case 0x4000:
      return "temperature";
    case 0x5000:
      return "device hardware";
    case 0x6000:
      return "device software";
    case 0x7000:
      return "additional modules";
    case 0x8000:
      return "monitoring";
    case 0x9000:
      return "external error";
    default:
      return "unknown";
  }
}

}  // namespace ogpoe::hal::canopen
