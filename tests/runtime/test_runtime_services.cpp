// The runtime's services around the loop: telemetry log + decoder, checkpoint resume, the
// operator link (in-process and over the socket), SIGTERM -> orderly safe stop, and
// realtime = enforce refusing to start when its set-up fails.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "ogpoe/runtime/loopback_plant.hpp"
#include "ogpoe/runtime/operator_link.hpp"
#include "ogpoe/runtime/runtime.hpp"
#include "runtime_fixture.hpp"
#include "scratch_paths.hpp"

namespace ogpoe::runtime {
namespace {

using test::FollowApp;
using test::TestLearner;
using test::TestSnapshot;

const double kHome[8] = {};

std::string temp(const std::string& name) {
  return ::ogpoe::test::scratch_path("ogpoe_svc_" + name);
}

std::string slurp(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) s.append(buf, n);
  return s;
}

TEST(Telemetry, EveryLockstepCycleIsLoggedAndDecodes) {
  RuntimeConfig cfg = test::test_config();
  cfg.telemetry_path = temp("lockstep.tlm");
  SimulatedClock clock(0);
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  Runtime<TestLearner> rt(cfg, learner, plant, app, [](const std::string&) {});
  std::string err;
  ASSERT_TRUE(rt.init(err)) << err;
  rt.run_lockstep(clock, 6000);
  EXPECT_EQ(rt.telemetry().written(), 6000u);
  std::FILE* csv = std::tmpfile();
  ASSERT_NE(csv, nullptr);
  std::uint64_t records = 0;
  ASSERT_TRUE(decode_telemetry(cfg.telemetry_path, csv, err, &records)) << err;
  EXPECT_TRUE(err.empty()) << err;
  EXPECT_EQ(records, 6000u);
  const std::string text = slurp(csv);
  std::fclose(csv);
  std::istringstream lines(text);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("tick,planned_ns,wake_ns,latency_ns,state,reason,", 0), 0u) << header;
  EXPECT_NE(header.find(",q5,"), std::string::npos);
  EXPECT_NE(header.find(",mean2,"), std::string::npos);
  EXPECT_NE(header.find("wake_latency_ns"), std::string::npos);
  std::string first;
  std::getline(lines, first);
  EXPECT_EQ(first.rfind("0,1000000,1000000,0,initialisation,none,", 0), 0u) << first;
  std::size_t rows = 1;
  std::string line;
  std::string last;
  while (std::getline(lines, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, 6000u);
  EXPECT_NE(last.find(",learning,"), std::string::npos) << last;
  EXPECT_NE(text.find(",learning,none,"), std::string::npos);
}

TEST(Telemetry, TruncatedLogDecodesCompleteRecordsAndSaysSo) {
  RuntimeConfig cfg = test::test_config();
  cfg.telemetry_path = temp("trunc.tlm");
  SimulatedClock clock(0);
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  Runtime<TestLearner> rt(cfg, learner, plant, app, [](const std::string&) {});
  std::string err;
  ASSERT_TRUE(rt.init(err));
  rt.run_lockstep(clock, 100);
  const long size = static_cast<long>(sizeof(TelemetryFileHeader) + 100 * sizeof(TelemetryRecord));
  ASSERT_EQ(::truncate(cfg.telemetry_path.c_str(), size - 17), 0);
  std::FILE* csv = std::tmpfile();
  std::uint64_t records = 0;
  ASSERT_TRUE(decode_telemetry(cfg.telemetry_path, csv, err, &records));
  std::fclose(csv);
  EXPECT_EQ(records, 99u);
  EXPECT_NE(err.find("truncated last record"), std::string::npos) << err;
  // Not a telemetry file at all:
  const std::string bogus = temp("bogus.tlm");
  std::ofstream(bogus) << "hello, this is not telemetry at all........";
  csv = std::tmpfile();
  EXPECT_FALSE(decode_telemetry(bogus, csv, err, &records));
  std::fclose(csv);
  EXPECT_NE(err.find("not an ogpoe telemetry file"), std::string::npos);
}

TEST(CheckpointResume, SecondRunResumesStraightIntoLearning) {
  RuntimeConfig cfg = test::test_config();
  cfg.checkpoint_dir = temp("resume");
  std::system(("rm -rf '" + cfg.checkpoint_dir + "'").c_str());
  std::uint64_t version_after_first = 0;
  {
    SimulatedClock clock(0);
    LoopbackPlant plant(clock, 6, kHome);
    TestLearner learner;
    FollowApp app;
    Runtime<TestLearner> rt(cfg, learner, plant, app, [](const std::string&) {});
    std::string err;
    ASSERT_TRUE(rt.init(err)) << err;
    EXPECT_EQ(rt.resumed_sequence(), 0u);
    rt.run_lockstep(clock, 6000);
    ASSERT_EQ(rt.status().checkpoints_saved.load(), 1u) << "final checkpoint at the end";
    version_after_first = learner.version();
    ASSERT_GT(version_after_first, 1u);
  }
  std::vector<std::string> logs;
  SimulatedClock clock(0);
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  Runtime<TestLearner> rt(cfg, learner, plant, app,
                          [&logs](const std::string& m) { logs.push_back(m); });
  std::string err;
  ASSERT_TRUE(rt.init(err)) << err;
  EXPECT_EQ(rt.resumed_sequence(), 1u);
  EXPECT_EQ(learner.version(), version_after_first);
  ASSERT_FALSE(logs.empty());
  EXPECT_NE(logs[0].find("resumed from checkpoint"), std::string::npos);
  rt.run_lockstep(clock, 200);
  const RuntimeStatus& st = rt.status();
  EXPECT_EQ(st.machine.recent(1).reason, Reason::ResumedFromCheckpoint);
  EXPECT_EQ(st.init_samples.load(), 0u) << "no initialisation after a resume";
  EXPECT_GT(app.predictions_, 190u) << "predicts from the first cycles on";
  EXPECT_EQ(st.checkpoint_sequence.load(), 2u);
}

TEST(CheckpointResume, PeriodicCheckpointsDuringARealtimeRun) {
  RuntimeConfig cfg = test::test_config();
  cfg.tracker_stale_ms = 1000;
  cfg.joint_stale_ms = 1000;
  cfg.init_timeout_ms = 5000;
  cfg.checkpoint_dir = temp("periodic");
  cfg.checkpoint_period_s = 0.25;
  cfg.checkpoint_keep = 2;
  std::system(("rm -rf '" + cfg.checkpoint_dir + "'").c_str());
  MonotonicClock clock;
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  Runtime<TestLearner> rt(cfg, learner, plant, app, [](const std::string&) {});
  std::string err;
  ASSERT_TRUE(rt.init(err)) << err;
  ASSERT_EQ(rt.run_realtime(1300, false), 0);
  const RuntimeStatus& st = rt.status();
  // 1.3 s: periodic saves at 0.25 s intervals plus the final one at shutdown.
  EXPECT_GE(st.checkpoints_saved.load(), 4u);
  EXPECT_EQ(st.checkpoint_failures.load(), 0u);
  CheckpointStore store(cfg.checkpoint_dir, 2);
  const std::vector<std::uint64_t> left = store.list();
  ASSERT_EQ(left.size(), 2u) << "older checkpoints pruned (keep = 2)";
  EXPECT_EQ(left.back(), st.checkpoint_sequence.load());
}

TEST(OperatorLink, HandlesStatusHistogramStopAndErrors) {
  RuntimeStatus st;
  st.machine.start(false, 0, 0);
  st.timing[Stage::WakeLatency].record(12'000);
  st.timing[Stage::WakeLatency].record(15'500);
  st.experts.store(7);
  OperatorServer srv(st);
  const std::string s = srv.handle("status\n");
  EXPECT_NE(s.find("state: initialisation"), std::string::npos) << s;
  EXPECT_NE(s.find("experts_K: 7"), std::string::npos);
  EXPECT_NE(s.find("model_age_s: none"), std::string::npos);
  EXPECT_NE(s.find("wake_latency"), std::string::npos);
  const std::string h = srv.handle("hist wake_latency");
  EXPECT_NE(h.find("\n12: 1\n15: 1\n"), std::string::npos) << h;
  EXPECT_EQ(srv.handle("hist nope").rfind("error: unknown stage", 0), 0u);
  EXPECT_EQ(srv.handle("reboot").rfind("error: unknown request", 0), 0u);
  EXPECT_FALSE(st.stop_requested.load());
  EXPECT_EQ(srv.handle("stop"), "ok: safe stop requested\n");
  EXPECT_TRUE(st.stop_requested.load());
}

TEST(OperatorLink, StopsARealtimeRunOverTheSocket) {
  RuntimeConfig cfg = test::test_config();
  cfg.tracker_stale_ms = 1000;
  cfg.joint_stale_ms = 1000;
  cfg.init_timeout_ms = 5000;
  cfg.operator_socket = temp("op.sock");
  MonotonicClock clock;
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  Runtime<TestLearner> rt(cfg, learner, plant, app, [](const std::string&) {});
  std::string err;
  ASSERT_TRUE(rt.init(err)) << err;
  std::string status_reply;
  std::string stop_reply;
  std::thread operator_thread([&] {
    std::string e;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    operator_request(cfg.operator_socket, "status", status_reply, e);
    operator_request(cfg.operator_socket, "stop", stop_reply, e);
  });
  const int rc = rt.run_realtime(60000, false);  // would run a minute without the stop
  operator_thread.join();
  EXPECT_EQ(rc, 0);
  EXPECT_NE(status_reply.find("state: "), std::string::npos) << status_reply;
  EXPECT_NE(status_reply.find("ticks: "), std::string::npos);
  EXPECT_EQ(stop_reply, "ok: safe stop requested\n");
  EXPECT_EQ(rt.status().machine.stop_reason(), Reason::OperatorStop);
  EXPECT_LT(rt.status().ticks.load(), 20000u);
  std::string reply;
  EXPECT_FALSE(operator_request(cfg.operator_socket, "status", reply, err)) << "socket closed";
}

TEST(Signals, SigtermIsAnOrderlySafeStop) {
  RuntimeConfig cfg = test::test_config();
  cfg.tracker_stale_ms = 1000;
  cfg.joint_stale_ms = 1000;
  cfg.init_timeout_ms = 5000;
  MonotonicClock clock;
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  Runtime<TestLearner> rt(cfg, learner, plant, app, [](const std::string&) {});
  std::string err;
  ASSERT_TRUE(rt.init(err)) << err;
  std::thread killer([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    kill(getpid(), SIGTERM);
  });
  const int rc = rt.run_realtime(60000, true);
  killer.join();
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(rt.status().machine.state(), RunState::SafeStop);
  EXPECT_EQ(rt.status().machine.stop_reason(), Reason::Signal);
  EXPECT_LT(rt.status().ticks.load(), 20000u);
}

TEST(Realtime, EnforceRefusesToStartWhenTheSetupFails) {
  RuntimeConfig cfg = test::test_config();
  cfg.realtime = RealtimeMode::Enforce;
  cfg.rt_cpu = 1023;  // no such CPU: pinning fails, so enforce must refuse
  MonotonicClock clock;
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  std::vector<std::string> logs;
  Runtime<TestLearner> rt(cfg, learner, plant, app,
                          [&logs](const std::string& m) { logs.push_back(m); });
  std::string err;
  ASSERT_TRUE(rt.init(err));
  EXPECT_EQ(rt.run_realtime(100, false), 1);
  EXPECT_EQ(rt.status().ticks.load(), 0u) << "not a single cycle ran";
  EXPECT_EQ(plant.writes(), 0u);
  ASSERT_FALSE(logs.empty());
  bool mentioned = false;
  for (const auto& l : logs) mentioned = mentioned || l.find("realtime") != std::string::npos;
  EXPECT_TRUE(mentioned);
}

TEST(Realtime, BestEffortWarnsAndRuns) {
  RuntimeConfig cfg = test::test_config();
  cfg.rt_cpu = 1023;
  cfg.tracker_stale_ms = 1000;
  cfg.joint_stale_ms = 1000;
  MonotonicClock clock;
  LoopbackPlant plant(clock, 6, kHome);
  TestLearner learner;
  FollowApp app;
  std::vector<std::string> logs;
  Runtime<TestLearner> rt(cfg, learner, plant, app,
                          [&logs](const std::string& m) { logs.push_back(m); });
  std::string err;
  ASSERT_TRUE(rt.init(err));
  EXPECT_EQ(rt.run_realtime(100, false), 0);
  EXPECT_EQ(rt.status().ticks.load(), 100u);
  std::size_t warnings = 0;
  for (const auto& l : logs) warnings += l.find("best-effort realtime") != std::string::npos;
  EXPECT_EQ(warnings, 1u) << "warns exactly once";
  EXPECT_NE(rt.rt_report().text[0], '\0');
}

}  // namespace
}  // namespace ogpoe::runtime
