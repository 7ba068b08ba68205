// ogpoe-robot's command line: --check-config exits 0 on the example and 2 with one line per
// problem on a bad file; a bad command line is 2 with the usage; a missing CAN interface is a
// start-up failure (1) that names the interface.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace {

struct RobotRun {
  int status = -1;
  std::string out;  // stdout and stderr
};

RobotRun run(const std::string& args) {
  RobotRun r;
  const std::string cmd = std::string(OGPOE_ROBOT_BIN) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) r.out += buf;
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(RobotCli, CheckConfigOfTheExampleIsOk) {
  const RobotRun r = run(std::string("--config ") + OGPOE_ROBOT_EXAMPLE + " --check-config");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find(": ok (6 joints on can0, tracker /dev/ttyUSB0, 600 trajectory points"),
            std::string::npos)
      << r.out;
}

TEST(RobotCli, CheckConfigListsEveryProblemAndExits2) {
  const std::string path = testing::TempDir() + "ogpoe_robot_bad.conf";
  {
    std::ofstream f(path);
    f << "rt_priority = 30\ntrainer_priority = 40\nn_new = 2\nbogus = 1\ntracker_baud = 7\n";
  }
  const RobotRun r = run("--config " + path + " --check-config");
  EXPECT_EQ(r.status, 2);
  // unknown key, bad baud, trainer priority, n_new, missing tracker device: one line each
  EXPECT_EQ(lines(r.out), 5) << r.out;
  EXPECT_NE(r.out.find(path + ": line 4: unknown key 'bogus'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("must be below rt_priority"), std::string::npos) << r.out;
  std::remove(path.c_str());
}

TEST(RobotCli, BadCommandLineAndMissingFile) {
  RobotRun r = run("--bogus");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("usage: ogpoe-robot --config FILE"), std::string::npos) << r.out;
  r = run("--config /nonexistent/robot.conf --check-config");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("cannot read config file"), std::string::npos) << r.out;
}

TEST(RobotCli, AMissingCanInterfaceIsAStartUpFailure) {
  const std::string path = testing::TempDir() + "ogpoe_robot_nocan.conf";
  {
    std::ofstream f(path);
    f << "can_interface = ogpoe_none0\ntracker_device = /dev/null\nrealtime = best-effort\n";
  }
  const RobotRun r = run("--config " + path);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("cannot open CAN interface ogpoe_none0"), std::string::npos) << r.out;
  std::remove(path.c_str());
}

}  // namespace
