// Replays every file of the fuzz corpus (seeds and every crash/regression input found by
// scripts/fuzz.sh) through the fuzz targets, built with gcc as ordinary code: a fixed bug
// stays fixed. The targets abort() on a violated property, so a regression fails this test.
#include <gtest/gtest.h>

#include <dirent.h>

#include <cstdio>
#include <string>
#include <vector>

int ogpoe_fuzz_ndi_parser(const std::uint8_t* data, std::size_t size) noexcept;
int ogpoe_fuzz_canopen(const std::uint8_t* data, std::size_t size) noexcept;
int ogpoe_fuzz_can_error(const std::uint8_t* data, std::size_t size) noexcept;
int ogpoe_fuzz_checkpoint(const std::uint8_t* data, std::size_t size) noexcept;
int ogpoe_fuzz_config(const std::uint8_t* data, std::size_t size) noexcept;
int ogpoe_fuzz_telemetry(const std::uint8_t* data, std::size_t size) noexcept;
int ogpoe_fuzz_stream_csv(const std::uint8_t* data, std::size_t size) noexcept;
#ifdef OGPOE_FUZZ_ROBOT_CONFIG
int ogpoe_fuzz_robot_config(const std::uint8_t* data, std::size_t size) noexcept;
#endif

namespace {
std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> out;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d))
      if (e->d_name[0] != '.') out.push_back(dir + "/" + e->d_name);
    closedir(d);
  }
  return out;
}
std::vector<std::uint8_t> read_all(const std::string& path) {
  std::vector<std::uint8_t> buf;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::uint8_t tmp[4096];
    std::size_t n = 0;
    while ((n = std::fread(tmp, 1, sizeof(tmp), f)) > 0) buf.insert(buf.end(), tmp, tmp + n);
    std::fclose(f);
  }
  return buf;
}
template <typename F>
std::size_t replay(const char* target, F fn) {
  const std::vector<std::string> files =
      files_in(std::string(OGPOE_SOURCE_DIR) + "/tests/fuzz/corpus/" + target);
  for (const std::string& p : files) {
    SCOPED_TRACE(p);
    const std::vector<std::uint8_t> data = read_all(p);
    EXPECT_EQ(fn(data.data(), data.size()), 0);
  }
  return files.size();
}
}  // namespace

TEST(FuzzCorpus, NdiParser) {
  EXPECT_GE(replay("ndi_parser", ogpoe_fuzz_ndi_parser), 4u);
}
TEST(FuzzCorpus, Canopen) {
  EXPECT_GE(replay("canopen", ogpoe_fuzz_canopen), 3u);
}
TEST(FuzzCorpus, CanError) {
  EXPECT_GE(replay("can_error", ogpoe_fuzz_can_error), 2u);
}
TEST(FuzzCorpus, Checkpoint) {
  EXPECT_GE(replay("checkpoint", ogpoe_fuzz_checkpoint), 3u);
}
TEST(FuzzCorpus, Config) {
  EXPECT_GE(replay("config", ogpoe_fuzz_config), 2u);
}
TEST(FuzzCorpus, Telemetry) {
  EXPECT_GE(replay("telemetry", ogpoe_fuzz_telemetry), 2u);
}
TEST(FuzzCorpus, StreamCsv) {
  EXPECT_GE(replay("stream_csv", ogpoe_fuzz_stream_csv), 2u);
}
#ifdef OGPOE_FUZZ_ROBOT_CONFIG
TEST(FuzzCorpus, RobotConfig) {
  EXPECT_GE(replay("robot_config", ogpoe_fuzz_robot_config), 3u);
}
#endif
TEST(FuzzCorpus, EmptyAndTinyInputs) {
  const std::uint8_t one[1] = {0xC4};
  EXPECT_EQ(ogpoe_fuzz_ndi_parser(nullptr, 0), 0);
  EXPECT_EQ(ogpoe_fuzz_ndi_parser(one, 1), 0);
  EXPECT_EQ(ogpoe_fuzz_canopen(nullptr, 0), 0);
  EXPECT_EQ(ogpoe_fuzz_canopen(one, 1), 0);
  for (auto* target :
       {ogpoe_fuzz_checkpoint, ogpoe_fuzz_config, ogpoe_fuzz_telemetry, ogpoe_fuzz_stream_csv}) {
    EXPECT_EQ(target(nullptr, 0), 0);
    EXPECT_EQ(target(one, 1), 0);
  }
}
