// sim/sarcos/mat_to_csv.py on a small MATLAB v5 file written here (level-5 MAT-file format,
// The MathWorks "MAT-File Format" document, ch. 1: 128-byte header, miMATRIX element with array
// flags, dimensions, name and a miDOUBLE real part in column-major order).
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "sarcos_data.hpp"

namespace {

void put32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

// rows x cols matrix `a` (row-major here) as variable `name`.
std::vector<std::uint8_t> mat_v5(const std::string& name, int rows, int cols,
                                 const std::vector<double>& a) {
  std::vector<std::uint8_t> f(128, ' ');
  const char* text = "MATLAB 5.0 MAT-file, written by ogpoe tests/sarcos";
  std::memcpy(f.data(), text, std::strlen(text));
  for (int i = 116; i < 124; ++i) f[static_cast<std::size_t>(i)] = 0;  // no subsystem data
  f[124] = 0x00;
  f[125] = 0x01;  // version 0x0100, little endian
  f[126] = 'I';
  f[127] = 'M';
  const std::size_t name_pad = (name.size() + 7) / 8 * 8;
  const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  std::vector<std::uint8_t> body;
  put32(body, 6);  // miUINT32 array flags
  put32(body, 8);
  put32(body, 6);  // mxDOUBLE_CLASS, no flags
  put32(body, 0);
  put32(body, 5);  // miINT32 dimensions
  put32(body, 8);
  put32(body, static_cast<std::uint32_t>(rows));
  put32(body, static_cast<std::uint32_t>(cols));
  put32(body, 1);  // miINT8 name
  put32(body, static_cast<std::uint32_t>(name.size()));
  for (std::size_t i = 0; i < name_pad; ++i)
    body.push_back(i < name.size() ? static_cast<std::uint8_t>(name[i]) : 0);
  put32(body, 9);  // miDOUBLE real part
  put32(body, static_cast<std::uint32_t>(n * 8));
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) {
      std::uint64_t u = 0;
      std::memcpy(&u, &a[static_cast<std::size_t>(r * cols + c)], 8);
      for (int i = 0; i < 8; ++i) body.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
    }
  put32(f, 14);  // miMATRIX
  put32(f, static_cast<std::uint32_t>(body.size()));
  f.insert(f.end(), body.begin(), body.end());
  return f;
}

bool has_scipy() {
  return std::system("/usr/bin/python3 -c 'import scipy.io, numpy' >/dev/null 2>&1") == 0;
}

std::string tmp_path(const std::string& leaf) {
  return std::string(::testing::TempDir()) + "ogpoe_mat_" + std::to_string(::getpid()) + "_" + leaf;
}

TEST(MatToCsv, RoundTripsBitIdentically) {
  if (!has_scipy()) GTEST_SKIP() << "/usr/bin/python3 with numpy and scipy is not installed";
  constexpr int kRows = 5;
  std::vector<double> a;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < sarcos::kCols; ++c)
      a.push_back(std::ldexp(1.0, r) * std::sin(0.37 * (r * sarcos::kCols + c) + 0.1) +
                  (c == 3 ? 1e-17 : 0.0) + (c == 5 ? -0.0 : 0.0) + (c == 7 ? 123456.789 : 0.0));
  a[2] = std::numeric_limits<double>::denorm_min();
  a[4] = -0.0;
  const std::string mat = tmp_path("a.mat"), csv = tmp_path("a.csv.gz");
  const auto bytes = mat_v5("sarcos_inv_test", kRows, sarcos::kCols, a);
  std::ofstream(mat, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  const std::string cmd = std::string("/usr/bin/python3 ") + OGPOE_MAT_TO_CSV + " " + mat + " " +
                          csv + " --cols 28 >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::vector<double> back;
  int rows = 0;
  std::string err;
  ASSERT_TRUE(sarcos::read_csv_gz(csv, sarcos::kCols, back, rows, err)) << err;
  ASSERT_EQ(rows, kRows);
  ASSERT_EQ(back.size(), a.size());
  EXPECT_EQ(std::memcmp(back.data(), a.data(), a.size() * sizeof(double)), 0);
  std::remove(mat.c_str());
  std::remove(csv.c_str());
}

TEST(MatToCsv, RejectsWrongShapeAndGarbage) {
  if (!has_scipy()) GTEST_SKIP() << "/usr/bin/python3 with numpy and scipy is not installed";
  const std::string mat = tmp_path("b.mat"), bad = tmp_path("c.mat"), csv = tmp_path("b.csv");
  const auto bytes = mat_v5("x", 2, 3, {1, 2, 3, 4, 5, 6});
  std::ofstream(mat, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  std::ofstream(bad) << "not a mat file\n";
  const std::string py = std::string("/usr/bin/python3 ") + OGPOE_MAT_TO_CSV + " ";
  EXPECT_NE(std::system((py + mat + " " + csv + " --cols 28 2>/dev/null").c_str()), 0);
  EXPECT_NE(std::system((py + bad + " " + csv + " 2>/dev/null").c_str()), 0);
  // A 2 x 3 matrix without the column check converts; the CSV reader then insists on 28 columns.
  ASSERT_EQ(std::system((py + mat + " " + csv + " >/dev/null").c_str()), 0);
  std::vector<double> back;
  int rows = 0;
  std::string err;
  EXPECT_FALSE(sarcos::read_csv_gz(csv, sarcos::kCols, back, rows, err));
  EXPECT_NE(err.find("columns"), std::string::npos) << err;
  ASSERT_TRUE(sarcos::read_csv_gz(csv, 3, back, rows, err)) << err;
  EXPECT_EQ(rows, 2);
  EXPECT_EQ(back, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  std::remove(mat.c_str());
  std::remove(bad.c_str());
  std::remove(csv.c_str());
}

}  // namespace
