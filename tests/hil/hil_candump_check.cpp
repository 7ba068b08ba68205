// Independent check of a bus recording: reads a can-utils `candump -L` log (recorded by
// candump, not by our code) and decodes every frame as CiA 301/402. Fails on any malformed
// frame and unless the log shows the full bring-up and cyclic exchange for every node.
//   ogpoe_hil_candump_check bus.log [--nodes 6] [--expect-emcy 3:2310]
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "hil_common.hpp"
#include "ogpoe/hal/canopen/codec.hpp"

namespace co = ogpoe::hal::canopen;
using ogpoe::hal::CanFrame;

namespace {
int hexval(char ch) {
  if (ch >= '0' && ch <= '9') return ch - '0';
  if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
  if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
  return -1;
}
/// "(1797272294.097938) vcan0 123#DEADBEEF" -> frame. False if the line is not a classic frame.
bool parse_line(const char* line, CanFrame& f) {
  const char* p = std::strchr(line, ')');
  if (p == nullptr) return false;
  p = std::strchr(p + 2, ' ');
  if (p == nullptr) return false;
  ++p;
  const char* hash = std::strchr(p, '#');
  if (hash == nullptr || hash[1] == '#') return false;  // CAN FD "##" is not CANopen CC
  const std::size_t id_len = static_cast<std::size_t>(hash - p);
  if (id_len != 3 && id_len != 8) return false;
  f = CanFrame{};
  for (std::size_t i = 0; i < id_len; ++i) {
    const int v = hexval(p[i]);
    if (v < 0) return false;
    f.id = (f.id << 4) | static_cast<std::uint32_t>(v);
  }
  if (id_len == 8) f.flags |= CanFrame::kFlagExtended;
  const char* d = hash + 1;
  if (*d == 'R') {
    f.flags |= CanFrame::kFlagRtr;
    return true;
  }
  while (hexval(d[0]) >= 0 && hexval(d[1]) >= 0) {
    if (f.len == 8) return false;
    f.data[f.len++] = static_cast<std::uint8_t>(hexval(d[0]) * 16 + hexval(d[1]));
    d += 2;
  }
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  ogpoe::hil::Checker c("hil_candump_check");
  if (argc < 2) return 2;
  const int nodes = std::atoi(ogpoe::hil::arg_value(argc, argv, "--nodes", "6"));
  const char* emcy = ogpoe::hil::arg_value(argc, argv, "--expect-emcy", nullptr);
  std::FILE* in = std::fopen(argv[1], "r");
  if (!c.check(in != nullptr, "candump log readable")) return 1;
  unsigned long lines = 0, unparsable = 0, invalid = 0, syncs = 0, nmt_start = 0;
  unsigned long kinds[10] = {};
  bool csp_set[128] = {}, csp_ack[128] = {}, op_enabled[128] = {}, cw_enable[128] = {},
       hb_op[128] = {}, boot[128] = {};
  unsigned long emcy_seen = 0;
  const int emcy_node = emcy ? std::atoi(emcy) : 0;
  const unsigned emcy_code =
      emcy && std::strchr(emcy, ':')
          ? static_cast<unsigned>(std::strtoul(std::strchr(emcy, ':') + 1, nullptr, 16))
          : 0;
  char line[256];
  while (std::fgets(line, sizeof(line), in) != nullptr) {
    ++lines;
    CanFrame f{};
    if (!parse_line(line, f)) {
      ++unparsable;
      continue;
    }
    const co::Message m = co::decode(f);
    kinds[static_cast<int>(m.kind)]++;
    switch (m.kind) {
      case co::MessageKind::Invalid:
        ++invalid;
        std::printf("hil_candump_check: invalid frame (%s): %s", m.error, line);
        break;
      case co::MessageKind::Sync:
        ++syncs;
        break;
      case co::MessageKind::Nmt:
        if (m.nmt_command == co::NmtCommand::Start) ++nmt_start;
        break;
      case co::MessageKind::SdoRequest:
        if (m.sdo == co::SdoCommand::DownloadRequest && m.index == co::kOdModesOfOperation &&
            m.value == static_cast<std::uint32_t>(co::kModeCyclicSyncPosition))
          csp_set[m.node_id] = true;
        break;
      case co::MessageKind::SdoReply:
        if (m.sdo == co::SdoCommand::DownloadAck && m.index == co::kOdModesOfOperation)
          csp_ack[m.node_id] = true;
        break;
      case co::MessageKind::Tpdo1:
        if (co::decode_statusword(m.word) == co::Cia402State::OperationEnabled)
          op_enabled[m.node_id] = true;
        break;
      case co::MessageKind::Rpdo1:
        if (m.word == co::cw::kEnableOperation) cw_enable[m.node_id] = true;
        break;
      case co::MessageKind::Heartbeat:
        if (m.nmt_state == co::NmtState::Operational) hb_op[m.node_id] = true;
        if (m.nmt_state == co::NmtState::BootUp) boot[m.node_id] = true;
        break;
      case co::MessageKind::Emcy:
        if (m.node_id == emcy_node && m.emcy_code == emcy_code) ++emcy_seen;
        break;
      default:
        break;
    }
  }
  std::fclose(in);
  std::printf(
      "hil_candump_check: %lu lines, %lu unparsable, %lu invalid; SYNC %lu, NMT %lu, "
      "EMCY %lu, TPDO1 %lu, RPDO1 %lu, SDO %lu/%lu, HB %lu, other %lu\n",
      lines, unparsable, invalid, kinds[static_cast<int>(co::MessageKind::Sync)],
      kinds[static_cast<int>(co::MessageKind::Nmt)], kinds[static_cast<int>(co::MessageKind::Emcy)],
      kinds[static_cast<int>(co::MessageKind::Tpdo1)],
      kinds[static_cast<int>(co::MessageKind::Rpdo1)],
      kinds[static_cast<int>(co::MessageKind::SdoRequest)],
      kinds[static_cast<int>(co::MessageKind::SdoReply)],
      kinds[static_cast<int>(co::MessageKind::Heartbeat)],
      kinds[static_cast<int>(co::MessageKind::Other)]);
  c.check(lines > 1000 && unparsable == 0, "log has > 1000 frames, all in candump -L format");
  c.check(invalid == 0, "every frame decodes as CiA 301/402");
  c.check(syncs >= 500, ">= 500 SYNC frames (2 s of cyclic exchange at 4 ms)");
  c.check(nmt_start >= 1, "NMT start (all nodes) sent");
  bool all = true;
  for (int n = 1; n <= nodes; ++n) {
    const bool ok =
        boot[n] && csp_set[n] && csp_ack[n] && hb_op[n] && cw_enable[n] && op_enabled[n];
    if (!ok)
      std::printf(
          "hil_candump_check: node %d: boot=%d csp_set=%d csp_ack=%d hb_op=%d cw=%d "
          "op_enabled=%d\n",
          n, boot[n], csp_set[n], csp_ack[n], hb_op[n], cw_enable[n], op_enabled[n]);
    all = all && ok;
  }
  c.check(all,
          "every node: boot-up, 0x6060=csp written+acked, heartbeat operational, "
          "controlword enable operation, statusword operation enabled");
  if (emcy != nullptr) c.check(emcy_seen >= 1, "the injected EMCY is on the bus");
  return c.exit_code();
}
