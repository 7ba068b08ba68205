// Cost of the HAL's RT-path work on this machine (not a pass/fail test): one CiA 402 master
// cycle with six drives answering over the in-process bus, and the NDI reply parser + BX
// decoder per reply.  Run: build/<dir>/tests/hal/ogpoe_bench_hal
#include <benchmark/benchmark.h>

#include "cia402_fixture.hpp"
#include "ogpoe/hal/ndi/protocol.hpp"

namespace co = ogpoe::hal::canopen;
namespace ndi = ogpoe::hal::ndi;

static void BM_MasterCycleSixDrives(benchmark::State& state) {
  ogpoe::test::Cia402Rig rig;
  if (!rig.bring_up()) {
    state.SkipWithError("bring-up failed");
    return;
  }
  int k = 0;
  for (auto _ : state) {
    rig.master.set_target(0, 0.01 + 1e-6 * (k++ % 1000));
    rig.master.cycle();  // timed: RX drain (6 TPDOs), supervision, 6 RPDOs + SYNC
    state.PauseTiming();
    rig.drives.poll(*rig.drive_port, rig.clock.now_ns());
    rig.clock.advance_ns(1000000);
    state.ResumeTiming();
  }
}
BENCHMARK(BM_MasterCycleSixDrives);

static void BM_NdiParseBxReply(benchmark::State& state) {
  ndi::BxReply bx{};
  bx.handle_count = 1;
  bx.handles[0].handle = 0x0A;
  bx.handles[0].status = ndi::HandleStatus::Valid;
  bx.handles[0].position_mm[2] = -300.0F;
  std::uint8_t wire[128];
  const std::size_t n = ndi::encode_bx(bx, wire, sizeof(wire));
  ndi::ReplyParser parser;
  static ndi::Reply r;
  for (auto _ : state) {
    parser.feed(wire, n);
    parser.next(r);
    ndi::BxReply out;
    benchmark::DoNotOptimize(ndi::decode_bx(r.data, r.len, out));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_NdiParseBxReply);
