// Fuzz target: the NDI reply parser, BX decoder and the tracker client fed arbitrary line
// bytes. Properties: no crash/UB (sanitizers), bounded buffers, every returned reply is
// CRC-consistent, and a decodable BX body survives encode -> parse -> decode unchanged.
#include <cstring>

#include "fuzz_entry.hpp"
#include "ogpoe/hal/ndi/protocol.hpp"
#include "ogpoe/hal/ndi/tracker_client.hpp"
#include "ogpoe/hal/null.hpp"
#include "ogpoe/hal/sim_serial.hpp"

namespace ndi = ogpoe::hal::ndi;

OGPOE_FUZZ_TARGET(ogpoe_fuzz_ndi_parser) {
  // 1. Parser + decoder, fed in chunks whose size comes from the first byte.
  const std::size_t chunk = size > 0 ? static_cast<std::size_t>(data[0] % 64) + 1 : 1;
  ndi::ReplyParser parser;
  static ndi::Reply r;
  for (std::size_t off = 0; off < size; off += chunk) {
    const std::size_t n = size - off < chunk ? size - off : chunk;
    parser.feed(data + off, n);
    OGPOE_FUZZ_CHECK(parser.buffered() <= ndi::ReplyParser::kBufferBytes);
    while (parser.next(r)) {
      if (r.kind == ndi::Reply::Kind::Ascii) {
        OGPOE_FUZZ_CHECK(r.len <= ndi::kMaxAsciiBytes + 4 && r.data[r.len] == 0);
        OGPOE_FUZZ_CHECK(r.wire_bytes == r.len + 5);
        (void)r.error_code();
        continue;
      }
      OGPOE_FUZZ_CHECK(r.kind == ndi::Reply::Kind::Binary && r.len <= ndi::kMaxBodyBytes);
      ndi::BxReply bx;
      if (ndi::decode_bx(r.data, r.len, bx) != ndi::BxError::Ok) continue;
      std::uint8_t wire[ndi::kMaxBodyBytes + 16];
      const std::size_t w = ndi::encode_bx(bx, wire, sizeof(wire));
      OGPOE_FUZZ_CHECK(w == r.len + 8);
      OGPOE_FUZZ_CHECK(std::memcmp(wire + 6, r.data, r.len) == 0);
    }
  }
  const ndi::ParserCounters& c = parser.counters();
  OGPOE_FUZZ_CHECK(c.bytes_in + c.overflow_bytes == size);

  // 2. The client consuming the same bytes as "tracker replies" in every state it reaches.
  ogpoe::hal::ManualClock clock(1);
  ogpoe::hal::SimSerialLink link(clock, 115200);
  ndi::NdiTrackerClient client;
  client.init(link.a(), clock, ndi::TrackerConfig{});
  client.start();
  for (std::size_t off = 0; off < size; off += chunk) {
    const std::size_t n = size - off < chunk ? size - off : chunk;
    std::size_t written = 0;
    link.b().write(data + off, n, written);
    std::uint8_t sink[512];
    ogpoe::hal::SerialChunk sc;
    while (link.b().read(sink, sizeof(sink), sc) == ogpoe::hal::IoStatus::Ok) {
    }
    client.poll();
    clock.advance_ns(5000000);
    OGPOE_FUZZ_CHECK(client.tool_count() <= ndi::kMaxHandles);
  }
  return 0;
}
