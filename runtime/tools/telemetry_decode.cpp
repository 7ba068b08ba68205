// ogpoe_telemetry_decode LOG [CSV]: turns a binary telemetry log (telemetry.hpp) into CSV, one
// row per RT cycle, on stdout or into CSV.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "ogpoe/runtime/telemetry.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(stderr, "usage: %s LOG [CSV]\n  decodes an ogpoe telemetry log to CSV\n", argv[0]);
    return 2;
  }
  std::FILE* out = stdout;
  if (argc == 3) {
    out = std::fopen(argv[2], "w");
    if (out == nullptr) {
      std::fprintf(stderr, "cannot create '%s'\n", argv[2]);
      return 1;
    }
  }
  std::string error;
  std::uint64_t records = 0;
  const bool ok = ogpoe::runtime::decode_telemetry(argv[1], out, error, &records);
  if (out != stdout) std::fclose(out);
  if (!error.empty()) std::fprintf(stderr, "%s\n", error.c_str());
  if (!ok) return 1;
  std::fprintf(stderr, "%llu records\n", static_cast<unsigned long long>(records));
  return 0;
}
