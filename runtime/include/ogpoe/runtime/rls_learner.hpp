// A recursive-least-squares learner satisfying the Learner concept (learner.hpp): an affine model
// y = W [x; 1] fitted online (Haykin, Adaptive Filter Theory, ch. 10), with predictive variance
// s2 (1 + phi' P phi) where s2 is the running mean of the a-priori squared residuals.
//
// It is the runtime's own reference learner for tests and benchmarks, independent of lib/'s
// OGPoE model. Its snapshot carries a version, an optional deterministic payload (to give the
// snapshot a realistic size) and a checksum, so a reader can prove it saw one consistent snapshot.
// Allocates never; add_batch is O(n D^2 + n R D).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "ogpoe/runtime/crc32.hpp"
#include "ogpoe/status.hpp"

namespace ogpoe::runtime {

template <int D, int R, std::size_t PayloadDoubles = 0>
class RlsLearner {
  static constexpr int F = D + 1;  // features: x and a bias
  static constexpr std::size_t kF = static_cast<std::size_t>(F);
  static constexpr std::size_t kRows = static_cast<std::size_t>(R);

 public:
  static constexpr int kInputDim = D;
  static constexpr int kOutputDim = R;

  struct Snapshot {
    std::uint64_t version;  ///< number of batches the model had absorbed (0 = no model)
    double weights[kRows][kF];
    double covariance[kF][kF];
    double noise_var;
    double payload[PayloadDoubles + 1];  ///< payload[i] = payload_value(version, i)
    std::uint64_t checksum;              ///< word hash of everything above

    bool predict(const double* x, double* mean, double* variance) const noexcept {
      if (version == 0) return false;
      double phi[kF];
      for (int i = 0; i < D; ++i) phi[i] = x[i];
      phi[D] = 1.0;
      double quad = 0.0;
      for (int i = 0; i < F; ++i) {
        double s = 0.0;
        for (int j = 0; j < F; ++j) s += covariance[i][j] * phi[j];
        quad += phi[i] * s;
      }
      for (int r = 0; r < R; ++r) {
        double m = 0.0;
        for (int i = 0; i < F; ++i) m += weights[r][i] * phi[i];
        mean[r] = m;
        variance[r] = noise_var * (1.0 + quad);
      }
      return true;
    }
    /// True when the checksum matches and the payload belongs to this version.
    bool consistent() const noexcept {
      if (checksum != compute_checksum()) return false;
      for (std::size_t i = 0; i <= PayloadDoubles; ++i)
        if (payload[i] != payload_value(version, i)) return false;
      return true;
    }
    /// A 64-bit multiply-xor hash over the words before `checksum` (cheap enough to verify on
    /// every read in the hand-off stress test).
    std::uint64_t compute_checksum() const noexcept {
      constexpr std::size_t kWords = offsetof(Snapshot, checksum) / sizeof(std::uint64_t);
      std::uint64_t h = 0x9E3779B97F4A7C15ULL;
      for (std::size_t i = 0; i < kWords; ++i) {
        std::uint64_t w = 0;
        std::memcpy(&w, reinterpret_cast<const unsigned char*>(this) + i * sizeof(w), sizeof(w));
        h = (h ^ w) * 0x100000001B3ULL;
        h ^= h >> 29;
      }
      return h;
    }
  };

  static double payload_value(std::uint64_t version, std::size_t i) noexcept {
    return static_cast<double>((version * 2654435761ULL + i) % 1000003ULL);
  }

  explicit RlsLearner(double prior_variance = 1e3, double initial_noise_var = 1e-6) noexcept
      : initial_noise_var_(initial_noise_var) {
    for (int i = 0; i < F; ++i)
      for (int j = 0; j < F; ++j) p_[i][j] = i == j ? prior_variance : 0.0;
    noise_var_ = initial_noise_var;
  }

  Status add_batch(const double* inputs, const double* targets, int n) noexcept {
    if (n <= 0 || inputs == nullptr || targets == nullptr) return Status::InvalidArgument;
    for (int k = 0; k < n * D; ++k)
      if (!std::isfinite(inputs[k])) return Status::NonFiniteInput;
    for (int k = 0; k < n * R; ++k)
      if (!std::isfinite(targets[k])) return Status::NonFiniteInput;
    for (int c = 0; c < n; ++c) update(inputs + c * D, targets + c * R);
    ++version_;
    return Status::Ok;
  }

  void export_snapshot(Snapshot& out) const noexcept {
    out.version = version_;
    std::memcpy(out.weights, w_, sizeof(w_));
    std::memcpy(out.covariance, p_, sizeof(p_));
    out.noise_var = noise_var_;
    for (std::size_t i = 0; i <= PayloadDoubles; ++i) out.payload[i] = payload_value(version_, i);
    out.checksum = out.compute_checksum();
  }

  // Serialised form: magic, D, R, version, samples, W, P, noise, crc32 of all preceding bytes.
  static constexpr std::uint32_t kMagic = 0x31534C52U;  // "RLS1"
  std::size_t serialized_size() const noexcept { return kSerializedSize; }
  std::size_t serialize(std::uint8_t* buffer, std::size_t capacity) const noexcept {
    if (buffer == nullptr || capacity < kSerializedSize) return 0;
    std::uint8_t* p = buffer;
    const std::uint32_t head[3] = {kMagic, static_cast<std::uint32_t>(D),
                                   static_cast<std::uint32_t>(R)};
    put(p, head, sizeof(head));
    put(p, &version_, sizeof(version_));
    put(p, &samples_, sizeof(samples_));
    put(p, w_, sizeof(w_));
    put(p, p_, sizeof(p_));
    put(p, &noise_var_, sizeof(noise_var_));
    const std::uint32_t crc = crc32(buffer, static_cast<std::size_t>(p - buffer));
    put(p, &crc, sizeof(crc));
    return kSerializedSize;
  }
  Status deserialize(const std::uint8_t* buffer, std::size_t size) noexcept {
    if (buffer == nullptr || size != kSerializedSize) return Status::CorruptData;
    std::uint32_t crc = 0;
    std::memcpy(&crc, buffer + kSerializedSize - sizeof(crc), sizeof(crc));
    if (crc != crc32(buffer, kSerializedSize - sizeof(crc))) return Status::CorruptData;
    std::uint32_t head[3];
    std::memcpy(head, buffer, sizeof(head));
    if (head[0] != kMagic || head[1] != static_cast<std::uint32_t>(D) ||
        head[2] != static_cast<std::uint32_t>(R))
      return Status::CorruptData;
    const std::uint8_t* p = buffer + sizeof(head);
    get(p, &version_, sizeof(version_));
    get(p, &samples_, sizeof(samples_));
    get(p, w_, sizeof(w_));
    get(p, p_, sizeof(p_));
    get(p, &noise_var_, sizeof(noise_var_));
    return Status::Ok;
  }

  int experts() const noexcept { return version_ == 0 ? 0 : 1; }
  std::uint64_t version() const noexcept { return version_; }
  std::uint64_t samples() const noexcept { return samples_; }

 private:
  static constexpr std::size_t kSerializedSize =
      3 * sizeof(std::uint32_t) + 2 * sizeof(std::uint64_t) + sizeof(double) * kRows * kF +
      sizeof(double) * kF * kF + sizeof(double) + 4;
  static void put(std::uint8_t*& p, const void* src, std::size_t n) noexcept {
    std::memcpy(p, src, n);
    p += n;
  }
  static void get(const std::uint8_t*& p, void* dst, std::size_t n) noexcept {
    std::memcpy(dst, p, n);
    p += n;
  }

  void update(const double* x, const double* y) noexcept {
    double phi[kF];
    for (int i = 0; i < D; ++i) phi[i] = x[i];
    phi[D] = 1.0;
    double pphi[kF];
    double denom = 1.0;
    for (int i = 0; i < F; ++i) {
      double s = 0.0;
      for (int j = 0; j < F; ++j) s += p_[i][j] * phi[j];
      pphi[i] = s;
      denom += phi[i] * s;
    }
    double sq = 0.0;
    for (int r = 0; r < R; ++r) {
      double pred = 0.0;
      for (int i = 0; i < F; ++i) pred += w_[r][i] * phi[i];
      const double e = y[r] - pred;
      sq += e * e;
      for (int i = 0; i < F; ++i) w_[r][i] += e * pphi[i] / denom;
    }
    for (int i = 0; i < F; ++i)
      for (int j = 0; j < F; ++j) p_[i][j] -= pphi[i] * pphi[j] / denom;
    // Running mean of the a-priori squared residual per output, a simple noise estimate.
    ++samples_;
    noise_var_ += (sq / R / denom - noise_var_) / static_cast<double>(samples_);
    if (!(noise_var_ > initial_noise_var_)) noise_var_ = initial_noise_var_;
  }

  double w_[kRows][kF] = {};
  double p_[kF][kF] = {};
  double noise_var_ = 0.0;
  double initial_noise_var_;
  std::uint64_t version_ = 0;
  std::uint64_t samples_ = 0;
};

}  // namespace ogpoe::runtime
