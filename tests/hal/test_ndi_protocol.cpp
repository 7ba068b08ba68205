// NDI combined-API framing: CRC, commands, ASCII and BX replies, the resynchronising parser.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "ogpoe/hal/ndi/protocol.hpp"

namespace ndi = ogpoe::hal::ndi;

namespace {
std::uint16_t crc_of(const char* s) {
  return ndi::crc16(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s));
}
ndi::BxReply sample_bx() {
  ndi::BxReply bx{};
  bx.handle_count = 3;
  bx.handles[0].handle = 0x0A;
  bx.handles[0].status = ndi::HandleStatus::Valid;
  bx.handles[0].q[0] = 0.5F;
  bx.handles[0].q[1] = 0.5F;
  bx.handles[0].q[2] = -0.5F;
  bx.handles[0].q[3] = 0.5F;
  bx.handles[0].position_mm[0] = 12.5F;
  bx.handles[0].position_mm[1] = -3.25F;
  bx.handles[0].position_mm[2] = -301.0F;
  bx.handles[0].rms_error_mm = 0.31F;
  bx.handles[0].port_status = 0x31;
  bx.handles[0].frame_number = 123456;
  bx.handles[1].handle = 0x0B;
  bx.handles[1].status = ndi::HandleStatus::Missing;
  bx.handles[1].port_status = 0x71;
  bx.handles[1].frame_number = 123456;
  bx.handles[2].handle = 0x0C;
  bx.handles[2].status = ndi::HandleStatus::Disabled;
  bx.system_status = 0x0002;
  return bx;
}
}  // namespace

TEST(NdiProtocol, Crc16MatchesTheApiGuideReplies) {
  // Replies every NDI user has seen: "OKAYA896" and "RESETBE6F".
  EXPECT_EQ(crc_of("OKAY"), 0xA896);
  EXPECT_EQ(crc_of("RESET"), 0xBE6F);
  // CRC-16/ARC check value over "123456789".
  EXPECT_EQ(crc_of("123456789"), 0xBB3D);
  EXPECT_EQ(ndi::crc16(nullptr, 0), 0);
}

TEST(NdiProtocol, CommandAndAsciiFraming) {
  std::uint8_t buf[64];
  std::size_t n = ndi::encode_command("PINIT", "0A", buf, sizeof(buf));
  ASSERT_EQ(n, std::strlen("PINIT:0A") + 5);
  const std::string s(reinterpret_cast<char*>(buf), n);
  EXPECT_EQ(s.substr(0, 8), "PINIT:0A");
  EXPECT_EQ(s.back(), '\r');
  std::uint32_t crc = 0;
  ASSERT_TRUE(ndi::parse_hex(s.c_str() + 8, 4, crc));
  EXPECT_EQ(crc, crc_of("PINIT:0A"));
  EXPECT_EQ(ndi::encode_command("PINIT", "0A", buf, 8), 0u) << "does not fit";
  n = ndi::encode_ascii_reply("OKAY", buf, sizeof(buf));
  EXPECT_EQ(std::string(reinterpret_cast<char*>(buf), n), "OKAYA896\r");
}

TEST(NdiProtocol, BxRoundTrip) {
  const ndi::BxReply in = sample_bx();
  std::uint8_t wire[512];
  const std::size_t n = ndi::encode_bx(in, wire, sizeof(wire));
  // 1 + (2+32+8) + (2+8) + 2 + 2 body, 6 header, 2 CRC
  ASSERT_EQ(n, 6u + 1u + 42u + 10u + 2u + 2u + 2u);
  EXPECT_EQ(wire[0], 0xC4);
  EXPECT_EQ(wire[1], 0xA5);
  ndi::ReplyParser parser;
  parser.feed(wire, n);
  ndi::Reply r;
  ASSERT_TRUE(parser.next(r));
  ASSERT_EQ(r.kind, ndi::Reply::Kind::Binary);
  EXPECT_EQ(r.wire_bytes, n);
  ndi::BxReply out;
  ASSERT_EQ(ndi::decode_bx(r.data, r.len, out), ndi::BxError::Ok);
  ASSERT_EQ(out.handle_count, 3);
  EXPECT_EQ(out.handles[0].status, ndi::HandleStatus::Valid);
  EXPECT_FLOAT_EQ(out.handles[0].position_mm[2], -301.0F);
  EXPECT_FLOAT_EQ(out.handles[0].q[2], -0.5F);
  EXPECT_FLOAT_EQ(out.handles[0].rms_error_mm, 0.31F);
  EXPECT_EQ(out.handles[0].frame_number, 123456u);
  EXPECT_EQ(out.handles[1].status, ndi::HandleStatus::Missing);
  EXPECT_EQ(out.handles[1].port_status, 0x71u);
  EXPECT_EQ(out.handles[2].status, ndi::HandleStatus::Disabled);
  EXPECT_EQ(out.system_status, 0x0002);
  EXPECT_EQ(parser.counters().crc_errors, 0u);
}

TEST(NdiProtocol, BxDecoderRejectsMalformedBodies) {
  const ndi::BxReply in = sample_bx();
  std::uint8_t wire[512];
  const std::size_t n = ndi::encode_bx(in, wire, sizeof(wire));
  const std::uint8_t* body = wire + 6;
  const std::size_t len = n - 8;
  ndi::BxReply out;
  for (std::size_t cut = 0; cut < len; ++cut)
    EXPECT_NE(ndi::decode_bx(body, cut, out), ndi::BxError::Ok) << "truncated at " << cut;
  std::uint8_t longer[600];
  std::memcpy(longer, body, len);
  longer[len] = 0;
  EXPECT_EQ(ndi::decode_bx(longer, len + 1, out), ndi::BxError::TrailingBytes);
  std::uint8_t bad[600];
  std::memcpy(bad, body, len);
  bad[2] = 0x03;  // handle status of record 0
  EXPECT_EQ(ndi::decode_bx(bad, len, out), ndi::BxError::BadStatus);
  bad[2] = 0x01;
  bad[0] = 9;  // 9 handles > kMaxHandles
  EXPECT_EQ(ndi::decode_bx(bad, len, out), ndi::BxError::TooManyHandles);
  std::memcpy(bad, body, len);
  const float nan = std::nanf("");
  std::memcpy(&bad[3], &nan, 4);  // q0 = NaN
  EXPECT_EQ(ndi::decode_bx(bad, len, out), ndi::BxError::NonFinite);
}

TEST(NdiProtocol, ParserResynchronisesAfterGarbageAndCrcErrors) {
  std::uint8_t stream[2048];
  std::size_t n = 0;
  const char garbage1[] = "\x01\xff junk OK\r";  // printable run ended by CR, bad CRC
  std::memcpy(stream, garbage1, sizeof(garbage1) - 1);
  n += sizeof(garbage1) - 1;
  stream[n++] = 0xC4;  // a false frame start
  stream[n++] = 0xA5;
  stream[n++] = 0x10;
  stream[n++] = 0x00;
  stream[n++] = 0x12;  // wrong header CRC
  stream[n++] = 0x34;
  n += ndi::encode_ascii_reply("OKAY", &stream[n], sizeof(stream) - n);
  std::uint8_t bx[512];
  const std::size_t nb = ndi::encode_bx(sample_bx(), bx, sizeof(bx));
  std::memcpy(&stream[n], bx, nb);
  stream[n + 20] ^= 0x40;  // corrupt the body of this copy
  n += nb;
  std::memcpy(&stream[n], bx, nb);  // an intact copy follows
  n += nb;
  n += ndi::encode_ascii_reply("ERROR0C", &stream[n], sizeof(stream) - n);

  // Feed byte by byte: the parser must not depend on chunking.
  ndi::ReplyParser parser;
  ndi::Reply r;
  int ascii = 0;
  int binary = 0;
  bool saw_error = false;
  for (std::size_t i = 0; i < n; ++i) {
    parser.feed(&stream[i], 1);
    while (parser.next(r)) {
      if (r.kind == ndi::Reply::Kind::Ascii) {
        ++ascii;
        if (r.is_error()) {
          saw_error = true;
          EXPECT_EQ(r.error_code(), 0x0C);
        } else {
          EXPECT_TRUE(r.is("OKAY"));
        }
      } else {
        ++binary;
        ndi::BxReply out;
        EXPECT_EQ(ndi::decode_bx(r.data, r.len, out), ndi::BxError::Ok);
      }
    }
  }
  EXPECT_EQ(ascii, 2);
  EXPECT_EQ(binary, 1) << "only the intact BX copy survives";
  EXPECT_TRUE(saw_error);
  EXPECT_EQ(parser.counters().crc_errors, 3u) << "ASCII junk, false header, corrupted body";
  EXPECT_GT(parser.counters().garbage_bytes, 0u);
  EXPECT_EQ(parser.buffered(), 0u);
}

TEST(NdiProtocol, ParserBoundsItsBuffer) {
  ndi::ReplyParser parser;
  std::uint8_t junk[ndi::ReplyParser::kBufferBytes + 100];
  std::memset(junk, 'A', sizeof(junk));  // printable, no CR, forever
  const std::size_t took = parser.feed(junk, sizeof(junk));
  EXPECT_EQ(took, ndi::ReplyParser::kBufferBytes);
  EXPECT_EQ(parser.counters().overflow_bytes, 100u);
  ndi::Reply r;
  while (parser.next(r)) {
  }
  EXPECT_LT(parser.buffered(), ndi::kMaxAsciiBytes + 6) << "an over-long line is dropped";
}
