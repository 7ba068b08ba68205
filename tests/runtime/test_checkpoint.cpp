// Checkpoints: round trip, resume, corrupt files reported and ignored, and crash safety -- a
// child process killed with SIGKILL in the middle of a save leaves the previous checkpoint
// loadable.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "ogpoe/runtime/checkpoint.hpp"
#include "ogpoe/runtime/rls_learner.hpp"
#include "ogpoe/runtime/worker.hpp"
#include "scratch_paths.hpp"

namespace ogpoe::runtime {
namespace {

using Learner = RlsLearner<6, 3>;

std::string fresh_dir(const std::string& name) {
  return ::ogpoe::test::scratch_path("ogpoe_ckpt_" + name);
}

std::vector<std::uint8_t> payload_of(const Learner& l) {
  std::vector<std::uint8_t> b(l.serialized_size());
  EXPECT_EQ(l.serialize(b.data(), b.size()), b.size());
  return b;
}

Learner trained(int batches) {
  Learner l;
  for (int k = 0; k < batches; ++k) {
    double x[6] = {0.1 * k, 0.2, -0.1 * k, 0.3, 0.0, 0.05 * k};
    double y[3] = {1.0 + k, 2.0, 3.0 - k};
    EXPECT_EQ(l.add_batch(x, y, 1), Status::Ok);
  }
  return l;
}

TEST(Checkpoint, SaveThenLoadNewestAndPruneOld) {
  const std::string dir = fresh_dir("roundtrip");
  std::vector<std::string> notes;
  CheckpointStore store(dir, 2, [&](const std::string& s) { notes.push_back(s); });
  ASSERT_TRUE(store.prepare());
  for (std::uint64_t seq = 1; seq <= 4; ++seq) {
    const auto p = payload_of(trained(static_cast<int>(seq)));
    ASSERT_TRUE(store.save(seq, p.data(), p.size()));
  }
  EXPECT_EQ(store.list(), (std::vector<std::uint64_t>{3, 4})) << "keep = 2";
  Learner l;
  const std::uint64_t got = store.load_latest([&](const std::vector<std::uint8_t>& p) {
    return l.deserialize(p.data(), p.size()) == Status::Ok;
  });
  EXPECT_EQ(got, 4u);
  EXPECT_EQ(l.version(), 4u);
  EXPECT_TRUE(notes.empty());
}

TEST(Checkpoint, CorruptNewestIsReportedAndIgnored) {
  const std::string dir = fresh_dir("corrupt");
  std::vector<std::string> notes;
  CheckpointStore store(dir, 5, [&](const std::string& s) { notes.push_back(s); });
  ASSERT_TRUE(store.prepare());
  for (std::uint64_t seq = 1; seq <= 3; ++seq) {
    const auto p = payload_of(trained(static_cast<int>(seq)));
    ASSERT_TRUE(store.save(seq, p.data(), p.size()));
  }
  {  // flip one payload byte of #3
    std::fstream f(store.path_for(3), std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(60);
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x40);
    f.seekp(60);
    f.write(&c, 1);
  }
  {  // truncate #2
    ASSERT_EQ(::truncate(store.path_for(2).c_str(), 50), 0);
  }
  Learner l;
  const std::uint64_t got = store.load_latest([&](const std::vector<std::uint8_t>& p) {
    return l.deserialize(p.data(), p.size()) == Status::Ok;
  });
  EXPECT_EQ(got, 1u);
  EXPECT_EQ(l.version(), 1u);
  EXPECT_EQ(store.corrupt_found(), 2u);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("payload checksum mismatch"), std::string::npos) << notes[0];
  EXPECT_NE(notes[1].find("truncated payload"), std::string::npos) << notes[1];
}

TEST(Checkpoint, PayloadTheLearnerRejectsIsIgnored) {
  const std::string dir = fresh_dir("reject");
  CheckpointStore store(dir, 5);
  ASSERT_TRUE(store.prepare());
  const auto good = payload_of(trained(2));
  ASSERT_TRUE(store.save(1, good.data(), good.size()));
  std::vector<std::uint8_t> bad(good);
  bad[20] ^= 1;  // the file checksum is computed over the bad bytes: only the learner notices
  ASSERT_TRUE(store.save(2, bad.data(), bad.size()));
  Learner l;
  EXPECT_EQ(store.load_latest([&](const std::vector<std::uint8_t>& p) {
    return l.deserialize(p.data(), p.size()) == Status::Ok;
  }),
            1u);
  EXPECT_EQ(l.version(), 2u);
}

TEST(Checkpoint, NothingToLoadInAnEmptyDirectory) {
  const std::string dir = fresh_dir("empty");
  CheckpointStore store(dir, 3);
  ASSERT_TRUE(store.prepare());
  EXPECT_EQ(store.load_latest([](const std::vector<std::uint8_t>&) { return true; }), 0u);
}

// A child saves a large checkpoint in small chunks; the parent SIGKILLs it once the temporary
// file is partly written. The previous checkpoint must load, and the partial file must be
// reported and removed.
TEST(Checkpoint, KilledMidSaveLeavesThePreviousCheckpointLoadable) {
#if defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "ThreadSanitizer: a forked child of a process with the sanitizer's background "
                  "thread stalls before writing; the release build runs this test";
#endif
  const std::string dir = fresh_dir("kill");
  const Learner first = trained(3);
  const auto first_payload = payload_of(first);
  int killed_mid_save = 0;
  for (int round = 0; round < 3; ++round) {
    std::vector<std::string> notes;
    CheckpointStore store(dir, 3, [&](const std::string& s) { notes.push_back(s); });
    ASSERT_TRUE(store.prepare());
    if (round == 0) {
      ASSERT_TRUE(store.save(1, first_payload.data(), first_payload.size()));
    }
    const std::uint64_t next = 100 + static_cast<std::uint64_t>(round);
    const std::string tmp = store.temp_path_for(next);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // 64 MB in 4 KB writes: slow enough to be caught in the middle.
      std::vector<std::uint8_t> big(64u << 20, 0xA5);
      store.save(next, big.data(), big.size(), 4096);
      _exit(0);
    }
    bool partial = false;
    for (int i = 0; i < 50000 && !partial; ++i) {  // up to ~5 s
      struct stat st {};
      if (::stat(tmp.c_str(), &st) == 0 && st.st_size > (1 << 20)) partial = true;
      timespec ts{0, 100000};
      nanosleep(&ts, nullptr);
    }
    kill(child, SIGKILL);
    int wstatus = 0;
    waitpid(child, &wstatus, 0);
    ASSERT_TRUE(WIFSIGNALED(wstatus)) << "the child must have been killed, not have finished";
    if (partial) ++killed_mid_save;
    struct stat st {};
    EXPECT_NE(::stat(store.path_for(next).c_str(), &st), 0) << "no final file for a killed save";
    Learner l;
    const std::uint64_t got = store.load_latest([&](const std::vector<std::uint8_t>& p) {
      return l.deserialize(p.data(), p.size()) == Status::Ok;
    });
    EXPECT_EQ(got, 1u);
    EXPECT_EQ(l.version(), first.version());
    EXPECT_EQ(payload_of(l), first_payload);
    if (partial) {
      ASSERT_FALSE(notes.empty());
      EXPECT_NE(notes[0].find("incomplete save"), std::string::npos) << notes[0];
      EXPECT_NE(::stat(tmp.c_str(), &st), 0) << "the partial temporary is removed";
    }
  }
  EXPECT_GE(killed_mid_save, 1) << "at least one kill must land in the middle of a save";
}

// The data-loss repro of issue 15: one good checkpoint, then three files the loader rejects with
// higher numbers (e.g. left by another format). Resuming used to restart the sequence at the
// accepted file, so the next save got a lower number than the rejected files and the pruning
// deleted it and the resumed one. Now rejected files are set aside (renamed) and saves number
// above everything seen; three starts in a row keep the learned model.
TEST(Checkpoint, RejectedFilesWithHigherNumbersNeverCostTheGoodCheckpoint) {
  const std::string dir = fresh_dir("rejected_high");
  const int keep = 2;
  {
    CheckpointStore store(dir, keep);
    ASSERT_TRUE(store.prepare());
    const auto p = payload_of(trained(3));
    ASSERT_TRUE(store.save(1, p.data(), p.size()));
  }
  for (const std::uint64_t seq : {498u, 499u, 500u}) {
    std::ofstream f(CheckpointStore(dir, keep).path_for(seq), std::ios::binary);
    f << "OGPCKPT0 an older format the loader does not read";
  }
  std::uint64_t resumed = 0;
  for (int start = 0; start < 3; ++start) {
    std::vector<std::string> notes;
    CheckpointStore store(dir, keep, [&](const std::string& s) { notes.push_back(s); });
    ASSERT_TRUE(store.prepare());
    Learner l;
    const std::uint64_t got = store.load_latest([&](const std::vector<std::uint8_t>& p) {
      return l.deserialize(p.data(), p.size()) == Status::Ok;
    });
    ASSERT_NE(got, 0u) << "start " << start << ": the learned model is gone";
    EXPECT_GT(got, resumed) << "start " << start;
    EXPECT_EQ(l.version(), 3u + static_cast<unsigned>(start)) << "start " << start;
    if (start == 0) {
      EXPECT_EQ(got, 1u);
      EXPECT_EQ(store.corrupt_found(), 3u);
      ASSERT_EQ(notes.size(), 3u);
      EXPECT_NE(notes[0].find("set aside"), std::string::npos) << notes[0];
      for (const std::uint64_t seq : {498u, 499u, 500u}) {
        struct stat st {};
        EXPECT_EQ(::stat((store.path_for(seq) + ".rejected").c_str(), &st), 0)
            << "the rejected file's bytes are kept";
      }
      EXPECT_EQ(store.next_sequence(), 501u);
    } else {
      EXPECT_EQ(store.corrupt_found(), 0u) << "set-aside files are not read again";
    }
    resumed = got;
    // Learn one more batch and save through the worker, as the runtime does.
    double x[6] = {0.3, 0.1, -0.2, 0.4, 0.1, 0.2};
    double y[3] = {4.0, 2.0, 1.0};
    ASSERT_EQ(l.add_batch(x, y, 1), Status::Ok);
    SampleRing samples;
    SnapshotBuffer<Learner::Snapshot> snapshots;
    RuntimeStatus status;
    MonotonicClock clock;
    TrainingWorker<Learner> worker(l, samples, snapshots, status, clock, WorkerConfig{}, &store,
                                   got);
    ASSERT_TRUE(worker.checkpoint());
    EXPECT_GT(worker.sequence(), 500u);
    const std::vector<std::uint64_t> files = store.list();
    ASSERT_FALSE(files.empty());
    EXPECT_EQ(files.back(), worker.sequence()) << "the new save is the newest file";
    EXPECT_LE(files.size(), static_cast<std::size_t>(keep));
  }
}

// Pruning removes only files older than the one just saved: never itself, never a newer one.
TEST(Checkpoint, ASaveNeverPrunesItselfOrANewerFile) {
  const std::string dir = fresh_dir("prune_newer");
  CheckpointStore store(dir, 1);
  ASSERT_TRUE(store.prepare());
  const auto p = payload_of(trained(2));
  ASSERT_TRUE(store.save(10, p.data(), p.size()));
  ASSERT_TRUE(store.save(5, p.data(), p.size()));
  EXPECT_EQ(store.list(), (std::vector<std::uint64_t>{5, 10}));
  ASSERT_TRUE(store.save(11, p.data(), p.size()));
  EXPECT_EQ(store.list(), (std::vector<std::uint64_t>{11})) << "keep = 1";
  EXPECT_EQ(store.next_sequence(), 12u);
}

}  // namespace
}  // namespace ogpoe::runtime
