// Telemetry: the RT loop pushes one fixed-size record per cycle into a drop-oldest SPSC ring; a
// logger thread drains it into a binary file (a header, then records back to back, little
// endian, host layout); runtime/tools/telemetry_decode.cpp turns a file into CSV.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <type_traits>

#include "ogpoe/runtime/io.hpp"
#include "ogpoe/runtime/spsc_ring.hpp"
#include "ogpoe/runtime/timing.hpp"

namespace ogpoe::runtime {

struct TelemetryRecord {
  std::uint64_t tick;
  std::int64_t planned_ns;  ///< the cycle's deadline
  std::int64_t wake_ns;     ///< actual wake-up
  std::uint8_t state;       ///< RunState
  std::uint8_t reason;      ///< Reason of the last stop/fault (0 = none)
  std::uint8_t joints;
  std::uint8_t outputs;
  std::uint8_t tracker_valid;
  std::uint8_t has_prediction;
  std::uint8_t pad0[2];
  std::uint32_t tracker_frame;
  std::uint32_t experts;
  std::uint64_t overruns;        ///< total missed periods so far
  std::uint64_t snapshot_count;  ///< snapshots the RT loop has acquired so far (model version)
  double joint_position[kMaxJoints];
  double command[kMaxJoints];  ///< command actually written (after safety)
  double tracker_m[3];
  double mean[kMaxOutputs];
  double variance[kMaxOutputs];
  std::int32_t stage_ns[kStageCount];  ///< this cycle's stage durations (WakeLatency first)
};
static_assert(std::is_trivially_copyable_v<TelemetryRecord> &&
                  std::is_standard_layout_v<TelemetryRecord>,
              "telemetry records are written as raw bytes");
static_assert(sizeof(TelemetryRecord) == 360, "the record layout is part of the file format");

struct TelemetryFileHeader {
  char magic[8];  ///< "OGPTLM01"
  std::uint32_t format_version;
  std::uint32_t record_bytes;
  std::uint32_t joints;
  std::uint32_t outputs;
  std::int64_t created_ns;
};
static_assert(sizeof(TelemetryFileHeader) == 32, "the header layout is part of the file format");
inline constexpr std::uint32_t kTelemetryFormatVersion = 1;

using TelemetryRing = SpscRing<TelemetryRecord, 4096>;

/// Writes the ring to a file. open/close are init/shutdown-only; drain() runs on the logger thread.
class TelemetryWriter {
 public:
  TelemetryWriter() = default;
  ~TelemetryWriter() { close(); }
  TelemetryWriter(const TelemetryWriter&) = delete;
  TelemetryWriter& operator=(const TelemetryWriter&) = delete;

  /// Creates/truncates the file and writes the header. False (errno kept) on failure.
  bool open(const std::string& path, int joints, int outputs, std::int64_t now_ns);
  /// Moves every available record from the ring to the file; returns the count written.
  std::size_t drain(TelemetryRing& ring);
  /// Flushes and closes (fsync so a log survives a power cut after an orderly stop).
  void close();
  bool is_open() const noexcept { return file_ != nullptr; }
  std::uint64_t written() const noexcept { return written_; }
  std::uint64_t write_errors() const noexcept { return write_errors_; }

 private:
  std::FILE* file_ = nullptr;
  std::uint64_t written_ = 0;
  std::uint64_t write_errors_ = 0;
};

/// Decodes a telemetry file to CSV on `out`. Returns false (message in `error`) when the file is
/// unreadable or its header is wrong; a truncated last record is reported in `error` but the
/// complete records are still written (returns true).
bool decode_telemetry(const std::string& path, std::FILE* out, std::string& error,
                      std::uint64_t* records = nullptr);

}  // namespace ogpoe::runtime
