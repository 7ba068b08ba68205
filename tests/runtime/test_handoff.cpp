// The lock-free hand-offs: the snapshot triple buffer (worker -> RT loop) and the drop-oldest
// SPSC ring (RT loop -> worker, RT loop -> logger). Both stress tests run under ThreadSanitizer
// too (build with -DOGPOE_SANITIZE=thread).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

#include "ogpoe/runtime/rls_learner.hpp"
#include "ogpoe/runtime/snapshot_buffer.hpp"
#include "ogpoe/runtime/spsc_ring.hpp"

namespace ogpoe::runtime {
namespace {

// ~1.6 KB snapshot with a payload tied to its version and a checksum over all of it.
using Learner = RlsLearner<6, 3, 120>;
using Snap = Learner::Snapshot;

TEST(SnapshotBuffer, NothingBeforeFirstPublish) {
  SnapshotBuffer<Snap> buf;
  EXPECT_EQ(buf.acquire(), nullptr);
  Learner l;
  l.export_snapshot(buf.back());
  buf.publish();
  const Snap* s = buf.acquire();
  ASSERT_NE(s, nullptr);
  EXPECT_TRUE(s->consistent());
  EXPECT_EQ(s->version, 0u);
  double x[6] = {};
  double m[3];
  double v[3];
  EXPECT_FALSE(s->predict(x, m, v)) << "version 0 holds no model";
}

TEST(SnapshotBuffer, ReaderAlwaysGetsTheNewestAndKeepsItUntilNextAcquire) {
  SnapshotBuffer<Snap> buf;
  Learner l;
  double x[6] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  double y[3] = {1, 2, 3};
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(l.add_batch(x, y, 1), Status::Ok);
    l.export_snapshot(buf.back());
    buf.publish();
  }
  const Snap* s = buf.acquire();
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->version, 3u);
  EXPECT_EQ(buf.superseded(), 2u);
  // A publish after acquire must not touch the reader's buffer.
  ASSERT_EQ(l.add_batch(x, y, 1), Status::Ok);
  l.export_snapshot(buf.back());
  buf.publish();
  EXPECT_EQ(s->version, 3u);
  EXPECT_TRUE(s->consistent());
  EXPECT_EQ(buf.current(), s);
  const Snap* s2 = buf.acquire();
  EXPECT_EQ(s2->version, 4u);
  EXPECT_NE(s2, s);
  EXPECT_EQ(buf.acquire(), s2) << "no new publish: same buffer";
}

// A worker publishing as fast as it can while the reader predicts 10^6 times; every read must
// come from one complete snapshot (checksum + version-derived payload).
TEST(SnapshotBuffer, StressEveryReadIsConsistent) {
  SnapshotBuffer<Snap> buf;
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> published{0};
  std::thread writer([&] {
    Learner l;
    double x[6];
    double y[3];
    std::uint64_t k = 0;
    while (!done.load(std::memory_order_relaxed)) {
      for (int d = 0; d < 6; ++d)
        x[d] = 0.01 * static_cast<double>((k + static_cast<unsigned>(d)) % 97);
      for (int r = 0; r < 3; ++r) y[r] = x[r] * 2.0 + 0.1 * r;
      ASSERT_EQ(l.add_batch(x, y, 1), Status::Ok);
      l.export_snapshot(buf.back());
      buf.publish();
      ++k;
    }
    published.store(k);
  });
  constexpr int kReads = 1000000;
  std::uint64_t last_version = 0;
  std::uint64_t distinct = 0;
  std::uint64_t inconsistent = 0;
  std::uint64_t predicted = 0;
  const double q[6] = {0.1, 0.2, 0.3, 0.1, 0.2, 0.3};
  while (buf.acquire() == nullptr) std::this_thread::yield();  // the writer's first publish
  for (int i = 0; i < kReads; ++i) {
    const Snap* s = buf.acquire();
    if (!s->consistent()) ++inconsistent;
    if (s->version < last_version) ++inconsistent;  // never goes back in time
    if (s->version != last_version) ++distinct;
    last_version = s->version;
    double m[3];
    double v[3];
    if (s->predict(q, m, v)) ++predicted;
  }
  done.store(true);
  writer.join();
  EXPECT_EQ(inconsistent, 0u);
  EXPECT_GT(predicted, static_cast<std::uint64_t>(kReads) / 2);
  EXPECT_GT(distinct, 100u) << "the writer must really have published concurrently";
  EXPECT_EQ(buf.published(), published.load());
  RecordProperty("publishes", static_cast<int>(published.load()));
  RecordProperty("distinct_versions_seen", static_cast<int>(distinct));
}

struct Item {
  std::uint64_t seq;
  std::uint64_t check;  // = ~seq * constant: a torn copy fails it
  double pad[6];
};

TEST(SpscRing, FifoOrderAndDropOldestWhenFull) {
  SpscRing<Item, 8> ring;
  Item it{};
  EXPECT_FALSE(ring.pop(it));
  for (std::uint64_t i = 0; i < 20; ++i) ring.push(Item{i, ~i * 3, {}});
  // 20 pushed into 8 slots: the 12 oldest are gone, 12..19 remain in order.
  for (std::uint64_t i = 12; i < 20; ++i) {
    ASSERT_TRUE(ring.pop(it));
    EXPECT_EQ(it.seq, i);
  }
  EXPECT_FALSE(ring.pop(it));
  EXPECT_EQ(ring.dropped(), 12u);
  EXPECT_EQ(ring.pushed(), 20u);
  EXPECT_EQ(ring.popped(), 8u);
}

TEST(SpscRing, StressConcurrentPushPopNeverTornNeverReordered) {
  SpscRing<Item, 64> ring;
  constexpr std::uint64_t kItems = 300000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems; ++i) {
      Item it{i, ~i * 3, {}};
      for (double& p : it.pad) p = static_cast<double>(i);
      ring.push(it);
    }
  });
  std::uint64_t got = 0;
  std::uint64_t torn = 0;
  std::uint64_t reordered = 0;
  std::uint64_t last = 0;
  bool first = true;
  const auto take = [&](const Item& it) {
    if (it.check != ~it.seq * 3 || it.pad[5] != static_cast<double>(it.seq)) ++torn;
    if (!first && it.seq <= last) ++reordered;
    first = false;
    last = it.seq;
    ++got;
  };
  Item it{};
  for (;;) {
    if (ring.pop(it)) {
      take(it);
    } else if (ring.pushed() == kItems) {  // producer done: one final drain
      while (ring.pop(it)) take(it);
      break;
    }
  }
  producer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(reordered, 0u);
  EXPECT_EQ(got + ring.dropped(), kItems) << "every element is either delivered or counted";
}

}  // namespace
}  // namespace ogpoe::runtime
