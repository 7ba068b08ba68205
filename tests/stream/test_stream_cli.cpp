// Runs the ogpoe-stream executable on files written by the test and checks its output.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include "ogpoe/toy/sinc.hpp"
#include "scratch_paths.hpp"

namespace {

struct ToolRun {
  int status;
  std::string out, err_tail;
};

ToolRun run(const std::string& args) {
  // Per process: ctest runs these tests as separate processes side by side, and a shared file let
  // one test read another's stderr (seen once as a missing "cannot open").
  static const std::string err_file = ::ogpoe::test::scratch_path("stream_err.txt");
  const std::string cmd = std::string(OGPOE_STREAM_EXE) + " " + args + " 2>" + err_file;
  ToolRun r{};
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) r.out += buf.data();
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_file);
  std::string line;
  while (std::getline(e, line)) r.err_tail = line;
  return r;
}

// The tool's JSON object: the last line of stdout.
std::string last_line(std::string out) {
  while (!out.empty() && out.back() == '\n') out.pop_back();
  const std::size_t nl = out.rfind('\n');
  return out.substr(nl == std::string::npos ? 0 : nl + 1);
}

std::string write_toy(const std::string& name, bool train) {
  const std::string path = ::ogpoe::test::scratch_path(name);
  std::ofstream f(path);
  const ogpoe::toy::SincStream s(0);
  if (train) {
    for (int i = 0; i < ogpoe::toy::SincStream::kTrain; ++i)
      f << s.x[static_cast<std::size_t>(i)] << "," << s.y[static_cast<std::size_t>(i)] << "\n";
  } else {
    for (int i = 0; i < ogpoe::toy::SincStream::kTest; i += 5)
      f << s.x_test[static_cast<std::size_t>(i)] << "," << s.y_test[static_cast<std::size_t>(i)]
        << "\n";
  }
  return path;
}

double json_number(const std::string& json, const std::string& key) {
  const auto pos = json.find("\"" + key + "\":");
  if (pos == std::string::npos) return -1e300;
  std::size_t start = pos + key.size() + 3;
  if (json[start] == '[') ++start;
  return std::stod(json.substr(start));
}

TEST(StreamCli, LearnsTheToyAndPrintsOneJsonLine) {
  const std::string train = write_toy("toy_train.csv", true),
                    test = write_toy("toy_test.csv", false);
  const std::string pred = ::ogpoe::test::scratch_path("toy_pred.csv");
  const ToolRun r =
      run("--train " + train + " --test " + test +
          " --dim 1 --M 10 --lambda 0.5 --batch 20 --init 20 --standardize --prequential"
          " --config paper --predictions " +
          pred + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err_tail;
  const std::string last = last_line(r.out);
  ASSERT_EQ(last.front(), '{') << last;
  EXPECT_LT(json_number(last, "rmse"), 0.08) << last;
  EXPECT_GE(json_number(last, "experts"), 3) << last;
  EXPECT_EQ(json_number(last, "samples"), 500) << last;
  EXPECT_EQ(json_number(last, "rejected"), 0) << last;
  for (const char* key : {"nmse", "mae", "nlpd", "capacity_hits", "train_seconds", "update_ms",
                          "predict_us", "free_energy", "prequential_rmse"})
    EXPECT_NE(last.find(std::string("\"") + key + "\""), std::string::npos) << key;
  std::ifstream p(pred);
  int rows = 0;
  std::string line;
  while (std::getline(p, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 1) << "mean,variance per row";
    if (rows == 1) {  // 17 significant digits (issue 14): the mean's mantissa has >= 15
      const std::string mean = line.substr(0, line.find(','));
      const std::string mantissa = mean.substr(0, mean.find_first_of("eE"));
      std::size_t digits = 0;
      bool leading = true;
      for (const char c : mantissa) {
        if (c < '0' || c > '9') continue;
        if (c == '0' && leading) continue;
        leading = false;
        ++digits;
      }
      EXPECT_GE(digits, 15u) << line;
    }
  }
  EXPECT_EQ(rows, 200);
}

// The fields and options added for the differential check (issue 17): the new fields come after
// "seed" (nothing before it changed), the new options are accepted and checked.
TEST(StreamCli, DiffcheckFieldsAndOptions) {
  const std::string train = write_toy("toy_train2.csv", true),
                    test = write_toy("toy_test2.csv", false);
  const ToolRun r = run("--train " + train + " --test " + test +
                        " --dim 1 --M 10 --lambda 0.5 --batch 20 --init 20 --jitter 1e-7"
                        " --max-evals 50 --shared-after 100 --fusion-nearest 2 --config paper"
                        " --quiet");
  ASSERT_EQ(r.status, 0) << r.err_tail;
  const std::string last = last_line(r.out);
  const std::size_t seed = last.find("\"seed\"");
  ASSERT_NE(seed, std::string::npos) << last;
  for (const char* key : {"hyper_first", "hyper_last", "expert_free_energy", "expert_hyper"}) {
    const std::size_t at = last.find(std::string("\"") + key + "\"");
    ASSERT_NE(at, std::string::npos) << key;
    EXPECT_GT(at, seed) << key << ": added after seed";
  }
  EXPECT_EQ(json_number(last, "samples"), 500) << last;
  const ToolRun bad = run("--train " + train + " --test " + test +
                          " --dim 1 --M 10 --lambda 0.5 --batch 20 --jitter -1");
  EXPECT_EQ(bad.status, 2);
}

TEST(StreamCli, BadInputsExitWithOneClearLine) {
  const std::string test = write_toy("toy_test2.csv", false);
  const std::string ragged = ::ogpoe::test::scratch_path("ragged.csv");
  std::ofstream(ragged) << "1,2\n3,4\n5\n";
  const std::string text = ::ogpoe::test::scratch_path("text.csv");
  std::ofstream(text) << "1,2\n3,abc\n";
  const std::string base = " --dim 1 --M 10 --lambda 0.5 --batch 20 --init 2 --test " + test;
  ToolRun r = run("--train /nonexistent.csv" + base);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err_tail.find("cannot open"), std::string::npos) << r.err_tail;
  r = run("--train " + ragged + base);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err_tail.find(":3: ragged row"), std::string::npos) << r.err_tail;
  r = run("--train " + text + base);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err_tail.find(":2: non-numeric field"), std::string::npos) << r.err_tail;
  // strtod reads "nan" and "inf": they are refused at the reader, not passed to the model.
  const std::string nan = ::ogpoe::test::scratch_path("nan.csv");
  std::ofstream(nan) << "1,2\n3,4\nnan,1\n";
  r = run("--train " + nan + base);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err_tail.find(":3: non-finite value"), std::string::npos) << r.err_tail;
  r = run("--train " + test + " --test " + test + " --dim 1 --M 13 --lambda 0.5 --batch 20");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err_tail.find("not built in"), std::string::npos) << r.err_tail;
  EXPECT_NE(r.err_tail.find("1x10x1"), std::string::npos) << "names the supported shapes";
  r = run("--train " + test + " --test " + test +
          " --dim 1 --M 10 --lambda 0.5 --batch 20 --bogus");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err_tail.find("unknown option"), std::string::npos) << r.err_tail;
}

// Issue 14: --config robust needs no --lambda; the robustness knobs are flags with checked
// values; --config paper keeps the paper's algorithm.
TEST(StreamCli, RobustConfigurationAndItsFlags) {
  const std::string train = write_toy("toy_train3.csv", true),
                    test = write_toy("toy_test3.csv", false);
  const std::string base = "--train " + train + " --test " + test +
                           " --dim 1 --M 10 --batch 20 --init 20 --standardize --quiet";
  ToolRun r = run(base + " --config robust");
  ASSERT_EQ(r.status, 0) << r.err_tail;
  const std::string last = last_line(r.out);
  EXPECT_EQ(json_number(last, "capacity_hits"), 0) << last;
  EXPECT_LT(json_number(last, "rmse"), 0.12) << last;
  EXPECT_EQ(json_number(last, "samples"), 500) << last;
  r = run(base +
          " --lambda 0.5 --capacity-policy grow --novelty 0.2 --lambda-lengthscales 2 "
          "--hyper-from-reservoir --shared-after 100 --forgetting 0.999 --greedy-z --prior-std 1");
  EXPECT_EQ(r.status, 0) << r.err_tail;
  // --config reservoir: the deferred 400-row fit (its fits need W = 1,000 samples; the toy has
  // 500, so --shared-after 100 makes them run at 100, 200 and 400). The toy is sorted in x, which
  // this configuration does not suit: experts opened under the first fit's theta (fitted on the
  // tails, sf2 0.011) never see data again (measured RMSE 0.304 against robust's 0.055,
  // docs/results/robots.md). A regression bound only.
  r = run(base + " --config reservoir --shared-after 100");
  ASSERT_EQ(r.status, 0) << r.err_tail;
  const std::string res = last_line(r.out);
  EXPECT_EQ(json_number(res, "capacity_hits"), 0) << res;
  EXPECT_LT(json_number(res, "rmse"), 0.35) << res;
  r = run(base +
          " --lambda 0.5 --hyper-from-reservoir --shared-after 100 --reservoir-rows 2 "
          "--defer-fit --max-iter 0");
  EXPECT_EQ(r.status, 0) << r.err_tail;
  r = run(base + " --config paper");  // the paper's configuration still needs --lambda
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err_tail.find("--lambda"), std::string::npos) << r.err_tail;
  for (const char* bad :
       {" --config fast", " --lambda 0.5 --capacity-policy merge", " --lambda 0.5 --novelty 1.5",
        " --lambda 0.5 --lambda-lengthscales -1", " --lambda 0.5 --forgetting 0",
        " --lambda 0.5 --forgetting 1.5", " --config reservoir --reservoir-rows 1",
        " --config reservoir --reservoir-rows 401", " --prior-std -1", " --prior-std nan",
        " --global maybe", " --global-gate -1", " --global-rebuild -3",
        " --config paper --lambda 0.5 --global on"}) {
    r = run(base + bad);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_FALSE(r.err_tail.empty()) << bad;
  }
}

// Issue 14: without --config the tool runs the default configuration (OgpoeConfig's defaults):
// no model flag is needed beyond the shape, and --lambda is optional. On the toy (sorted in x,
// D = 1: the first fit at 50 samples, the experts retrained until the reservoir's 400 rows are
// full) measured 2026-12-22: RMSE 0.074 (15 experts) on this toy; 0.063-0.087 on the four
// 500-sample sorted toys of scripts/robots/lowd_streams.py.
TEST(StreamCli, TheDefaultConfigurationNeedsNoModelFlags) {
  const std::string train = write_toy("toy_train4.csv", true),
                    test = write_toy("toy_test4.csv", false);
  const std::string base = "--train " + train + " --test " + test +
                           " --dim 1 --M 10 --batch 20 --init 20 --standardize --quiet";
  ToolRun r = run(base);
  ASSERT_EQ(r.status, 0) << r.err_tail;
  const std::string def = last_line(r.out);
  std::printf("default configuration on the toy: RMSE %.4f, %g experts\n", json_number(def, "rmse"),
              json_number(def, "experts"));
  EXPECT_LT(json_number(def, "rmse"), 0.11) << def;
  EXPECT_EQ(json_number(def, "capacity_hits"), 0) << def;
  EXPECT_EQ(json_number(def, "samples"), 500) << def;
  // The same as naming it, and as its flags spelt out.
  r = run(base + " --config default");
  ASSERT_EQ(r.status, 0) << r.err_tail;
  EXPECT_EQ(json_number(last_line(r.out), "rmse"), json_number(def, "rmse"));
  r = run(base +
          " --config paper --lambda 1.5 --shared-after 50 --hyper-from-reservoir "
          "--reservoir-rows 400 --defer-fit --retrain --max-iter 0 --fusion-nearest 3 "
          "--capacity-policy grow --novelty 0.1 --global on");
  ASSERT_EQ(r.status, 0) << r.err_tail;
  EXPECT_EQ(json_number(last_line(r.out), "rmse"), json_number(def, "rmse"));
}

}  // namespace
