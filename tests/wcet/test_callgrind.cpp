// Deterministic regression check (docs/wcet.md): instructions per call of predict() at both
// shapes and of one bound + gradient evaluation, counted by callgrind, against
// callgrind_recorded.txt. A change beyond kTolerance fails. Re-record after an intended change
// with `scripts/wcet.sh --record` (runs this test with OGPOE_WCET_RECORD=1).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace {

constexpr double kTolerance = 0.03;  // instruction counts are exact; 3% tolerates libm updates

struct Case {
  const char* name;
  const char* function;
  int calls;
};
constexpr Case kCases[] = {
    {"predict_sarcos", "ogpoe::wcet::predict_sarcos*", 50},
    {"predict_ctr", "ogpoe::wcet::predict_ctr*", 50},
    {"bound_sarcos", "ogpoe::wcet::evaluate_bound_sarcos*", 4},
};

std::string toolchain() {
#if defined(__x86_64__)
  const char* arch = "x86_64";
#elif defined(__aarch64__)
  const char* arch = "aarch64";
#else
  const char* arch = "other";
#endif
  std::string v = std::string(arch) + "-" + __VERSION__;
  // The instruction set changes the counts as much as the compiler does (OGPOE_TARGET_ARCH).
#if defined(__AVX2__)
  v += "-avx2";
#endif
#if defined(__FMA__)
  v += "-fma";
#endif
  for (char& c : v)
    if (c == ' ') c = '_';
  return v;
}

const char* skip_reason() {
  if (OGPOE_WCET_CROSS) return "cross build: valgrind cannot run the emulated target";
  if (OGPOE_WCET_SANITIZED) return "sanitizer build: counts differ";
#ifndef NDEBUG
  return "not an optimised (NDEBUG) build: the recorded counts are for Release";
#endif
  if (std::system("command -v valgrind > /dev/null 2>&1") != 0)
    return "valgrind is not installed (scripts/deps/wcet.txt)";
  return nullptr;
}

// Instructions counted inside `function` over the probe run, or -1.
double count_instructions(const Case& c, std::string& log) {
  const std::string base =
      std::string(testing::TempDir()) + "ogpoe_wcet_cg_" + std::to_string(getpid()) + "_" + c.name;
  const std::string out = base + ".out", txt = base + ".log";
  const std::string cmd = std::string("valgrind --tool=callgrind --callgrind-out-file=") + out +
                          " --collect-atstart=no '--toggle-collect=" + c.function + "' " +
                          OGPOE_WCET_PROBE + " " + c.name + " " + std::to_string(c.calls) + " > " +
                          txt + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream lf(txt);
  std::stringstream ls;
  ls << lf.rdbuf();
  log = ls.str();
  if (rc != 0) return -1;
  double total = -1;
  {
    std::ifstream f(out);
    std::string line;
    while (total < 0 && std::getline(f, line)) {
      if (line.rfind("totals:", 0) == 0 || line.rfind("summary:", 0) == 0)
        total = std::strtod(line.c_str() + line.find(':') + 1, nullptr);
    }
  }
  std::remove(out.c_str());
  std::remove(txt.c_str());
  return total;
}

std::map<std::string, std::string> read_recorded() {
  std::map<std::string, std::string> m;
  std::ifstream f(OGPOE_WCET_RECORDED);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    std::string k, v;
    if (is >> k >> v) m[k] = v;
  }
  return m;
}

TEST(Callgrind, InstructionCountsMatchRecorded) {
  if (const char* why = skip_reason()) GTEST_SKIP() << why;
  std::map<std::string, double> measured;
  for (const Case& c : kCases) {
    std::string log;
    const double total = count_instructions(c, log);
    ASSERT_GT(total, 0.0) << "callgrind run of " << c.name << " failed:\n" << log;
    measured[c.name] = total / c.calls;
    std::printf("  %-16s %12.0f instructions per call\n", c.name, measured[c.name]);
  }
  const char* record = std::getenv("OGPOE_WCET_RECORD");
  if (record != nullptr && std::string(record) == "1") {
    std::ofstream f(OGPOE_WCET_RECORDED);
    f << "# Instructions per call under valgrind --tool=callgrind (tests/wcet/test_callgrind.cpp)."
         "\n# Re-record with scripts/wcet.sh --record; compared within "
      << kTolerance * 100 << "%.\ntoolchain " << toolchain() << "\n";
    for (const auto& [k, v] : measured)
      f << k << " " << static_cast<long long>(std::llround(v)) << "\n";
    ASSERT_TRUE(f.good()) << "cannot write " << OGPOE_WCET_RECORDED;
    std::printf("recorded to %s\n", OGPOE_WCET_RECORDED);
    return;
  }
  const auto rec = read_recorded();
  ASSERT_TRUE(rec.count("toolchain"))
      << "no recorded values in " << OGPOE_WCET_RECORDED << "; run scripts/wcet.sh --record";
  if (rec.at("toolchain") != toolchain())
    GTEST_SKIP() << "recorded with " << rec.at("toolchain") << ", this build is " << toolchain()
                 << ": counts are only comparable for one compiler; re-record with "
                    "scripts/wcet.sh --record";
  for (const auto& [k, v] : measured) {
    ASSERT_TRUE(rec.count(k)) << "no recorded value for " << k << "; run scripts/wcet.sh --record";
    const double want = std::strtod(rec.at(k).c_str(), nullptr);
    const double change = (v - want) / want;
    EXPECT_LE(std::fabs(change), kTolerance)
        << k << ": " << static_cast<long long>(v) << " instructions per call vs recorded "
        << static_cast<long long>(want) << " (" << (change > 0 ? "+" : "") << change * 100
        << "%, tolerance " << kTolerance * 100
        << "%). If the change is intended (e.g. a lib/ speed-up), re-record with "
           "scripts/wcet.sh --record and commit tests/wcet/callgrind_recorded.txt.";
  }
}

}  // namespace
