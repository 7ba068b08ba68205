// CiA 301/402 frame codec: every encoder round-trips through the decoder; malformed frames
// decode as Invalid with a reason; the statusword table matches IEC 61800-7-201.
#include <gtest/gtest.h>

#include "ogpoe/hal/canopen/codec.hpp"

namespace co = ogpoe::hal::canopen;
using ogpoe::hal::CanFrame;

TEST(CanopenCodec, NmtSyncHeartbeatEmcy) {
  co::Message m = co::decode(co::make_nmt(co::NmtCommand::Start, 0));
  EXPECT_EQ(m.kind, co::MessageKind::Nmt);
  EXPECT_EQ(m.nmt_command, co::NmtCommand::Start);
  EXPECT_EQ(m.node_id, 0);
  m = co::decode(co::make_sync());
  EXPECT_EQ(m.kind, co::MessageKind::Sync);
  m = co::decode(co::make_heartbeat(5, co::NmtState::Operational));
  EXPECT_EQ(m.kind, co::MessageKind::Heartbeat);
  EXPECT_EQ(m.node_id, 5);
  EXPECT_EQ(m.nmt_state, co::NmtState::Operational);
  const std::uint8_t vendor[5] = {1, 2, 3, 4, 5};
  const CanFrame e = co::make_emcy(3, 0x8611, 0x81, vendor);
  EXPECT_EQ(e.id, 0x083u);
  m = co::decode(e);
  EXPECT_EQ(m.kind, co::MessageKind::Emcy);
  EXPECT_EQ(m.emcy_code, 0x8611);
  EXPECT_EQ(m.error_register, 0x81);
  EXPECT_STREQ(co::emcy_text(0x8611), "following error");
  EXPECT_STREQ(co::emcy_text(0x0000), "error reset / no error");
}

TEST(CanopenCodec, PdosCarrySignedPositions) {
  const CanFrame r = co::make_rpdo1(6, co::cw::kEnableOperation, -123456789);
  EXPECT_EQ(r.id, 0x206u);
  EXPECT_EQ(r.len, 6);
  co::Message m = co::decode(r);
  EXPECT_EQ(m.kind, co::MessageKind::Rpdo1);
  EXPECT_EQ(m.word, co::cw::kEnableOperation);
  EXPECT_EQ(m.position_counts, -123456789);
  m = co::decode(co::make_tpdo1(1, 0x1637, 2147483647));
  EXPECT_EQ(m.kind, co::MessageKind::Tpdo1);
  EXPECT_EQ(m.word, 0x1637);
  EXPECT_EQ(m.position_counts, 2147483647);
}

TEST(CanopenCodec, ExpeditedSdoAllSizes) {
  for (std::uint8_t size = 1; size <= 4; ++size) {
    const CanFrame f = co::make_sdo_download(2, 0x6060, 0, 0xAABBCC08U, size);
    EXPECT_EQ(f.data[0], static_cast<std::uint8_t>(0x23 | ((4 - size) << 2)));
    const co::Message m = co::decode(f);
    EXPECT_EQ(m.kind, co::MessageKind::SdoRequest);
    EXPECT_EQ(m.sdo, co::SdoCommand::DownloadRequest);
    EXPECT_EQ(m.size, size);
    EXPECT_EQ(m.index, 0x6060);
    const std::uint32_t mask = size == 4 ? 0xFFFFFFFFU : ((1U << (8 * size)) - 1U);
    EXPECT_EQ(m.value, 0xAABBCC08U & mask);
    const co::Message rep = co::decode(co::make_sdo_upload_reply(2, 0x6061, 0, 8, size));
    EXPECT_EQ(rep.kind, co::MessageKind::SdoReply);
    EXPECT_EQ(rep.sdo, co::SdoCommand::UploadReply);
    EXPECT_EQ(rep.value, 8u);
  }
  co::Message m = co::decode(co::make_sdo_download_ack(2, 0x1017, 0));
  EXPECT_EQ(m.sdo, co::SdoCommand::DownloadAck);
  EXPECT_EQ(m.index, 0x1017);
  m = co::decode(co::make_sdo_upload_request(2, 0x6041, 0));
  EXPECT_EQ(m.sdo, co::SdoCommand::UploadRequest);
  m = co::decode(co::make_sdo_abort(2, 0x6060, 0, co::sdo::kAbortValueRange, true));
  EXPECT_EQ(m.kind, co::MessageKind::SdoReply);
  EXPECT_EQ(m.sdo, co::SdoCommand::Abort);
  EXPECT_EQ(m.value, co::sdo::kAbortValueRange);
  CanFrame seg = co::make_sdo_download(2, 0x1008, 0, 0, 4);
  seg.data[0] = 0x21;  // segmented download initiate
  EXPECT_EQ(co::decode(seg).sdo, co::SdoCommand::Segmented);
}

TEST(CanopenCodec, MalformedFramesAreInvalidWithAReason) {
  CanFrame f = co::make_tpdo1(1, 0x0237, 0);
  f.len = 5;
  co::Message m = co::decode(f);
  EXPECT_EQ(m.kind, co::MessageKind::Invalid);
  EXPECT_NE(m.error, nullptr);
  f = co::make_nmt(co::NmtCommand::Start, 1);
  f.data[0] = 0x55;
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Invalid);
  f.data[0] = 0x01;
  f.data[1] = 200;
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Invalid);
  f = co::make_sync();
  f.len = 2;
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Invalid);
  f = co::make_heartbeat(1, co::NmtState::Operational);
  f.data[0] = 0x06;
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Invalid);
  f = co::make_sdo_download(1, 0x6040, 0, 6, 2);
  f.len = 7;
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Invalid);
  f.len = 8;
  f.data[0] = 0xE0;  // command specifier 7
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Invalid);
  f = co::make_tpdo1(1, 0, 0);
  f.flags = CanFrame::kFlagRtr;
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Invalid);
  f.flags = CanFrame::kFlagExtended;
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Invalid);
  f.flags = 0;
  f.len = 9;
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Invalid);
  f.len = 6;
  f.id = 0x900;
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Invalid);
  f.id = 0x281;  // TPDO2: well-formed, not used here
  EXPECT_EQ(co::decode(f).kind, co::MessageKind::Other);
}

TEST(CanopenCodec, StatuswordTableAndControlwordPath) {
  using S = co::Cia402State;
  EXPECT_EQ(co::decode_statusword(0x0000), S::NotReadyToSwitchOn);
  EXPECT_EQ(co::decode_statusword(0x0250), S::SwitchOnDisabled);
  EXPECT_EQ(co::decode_statusword(0x0231), S::ReadyToSwitchOn);
  EXPECT_EQ(co::decode_statusword(0x0233), S::SwitchedOn);
  EXPECT_EQ(co::decode_statusword(0x1637), S::OperationEnabled);
  EXPECT_EQ(co::decode_statusword(0x0217), S::QuickStopActive);
  EXPECT_EQ(co::decode_statusword(0x021F), S::FaultReactionActive);
  EXPECT_EQ(co::decode_statusword(0x0218), S::Fault);
  EXPECT_EQ(co::controlword_towards_enabled(S::SwitchOnDisabled), co::cw::kShutdown);
  EXPECT_EQ(co::controlword_towards_enabled(S::ReadyToSwitchOn), co::cw::kSwitchOn);
  EXPECT_EQ(co::controlword_towards_enabled(S::SwitchedOn), co::cw::kEnableOperation);
  EXPECT_EQ(co::controlword_towards_enabled(S::Fault), co::cw::kFaultReset);
}
