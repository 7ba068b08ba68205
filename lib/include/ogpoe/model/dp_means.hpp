// Online DP-means partitioning (OGPoE paper eq. 7; Kulis & Jordan 2012). Each sample goes to the
// nearest cluster mean, or opens a new cluster when that mean is farther than the threshold.
// Two threshold conventions exist: the paper speaks of lambda as a radius (distance > lambda),
// Kulis & Jordan compare the squared distance with lambda. docs/model.md records which one
// reproduces the paper's toy result (the radius rule) and the evidence.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>

namespace ogpoe {

enum class DpMeansRule {
  Radius,          ///< new cluster when ||x - mu|| > lambda (the paper's reading; default)
  SquaredDistance  ///< new cluster when ||x - mu||^2 > lambda (Kulis & Jordan)
};

template <int D, int K>
class DpMeans {
 public:
  using Point = Eigen::Matrix<double, D, 1>;

  /// Index of the nearest mean and its squared distance (count() must be >= 1).
  template <class DX>
  int nearest(const Eigen::MatrixBase<DX>& x, double& squared_distance) const noexcept {
    int best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count_; ++k) {
      const double d = (means_.col(k) - x).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
    squared_distance = best_d;
    return best;
  }

  /// The same in a weighted metric: d^2 = sum_d w_d (x_d - mu_d)^2 (e.g. w = 1 / l^2: distances
  /// in units of the kernel's lengthscales).
  template <class DX>
  int nearest(const Eigen::MatrixBase<DX>& x, const Point& w,
              double& squared_distance) const noexcept {
    int best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count_; ++k) {
      const double d = (means_.col(k) - x).cwiseAbs2().dot(w);
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
    squared_distance = best_d;
    return best;
  }

  /// True when a sample at this squared distance from its nearest mean opens a new cluster.
  bool opens_cluster(double squared_distance, double lambda, DpMeansRule rule) const noexcept {
    return rule == DpMeansRule::Radius ? squared_distance > lambda * lambda
                                       : squared_distance > lambda;
  }

  /// Opens a cluster at x (its mean; zero samples so far). Returns its index, or -1 when full.
  template <class DX>
  int open(const Eigen::MatrixBase<DX>& x) noexcept {
    if (count_ >= K) return -1;
    means_.col(count_) = x;
    samples_(count_) = 0;
    return count_++;
  }

  /// Running-mean update with `m` new samples whose sum is `sum` (after a batch).
  void absorb(int k, const Point& sum, std::int64_t m) noexcept {
    if (m <= 0) return;
    const double total = static_cast<double>(samples_(k) + m);
    means_.col(k) = (static_cast<double>(samples_(k)) * means_.col(k) + sum) / total;
    samples_(k) += m;
  }

  int count() const noexcept { return count_; }
  static constexpr int capacity() noexcept { return K; }
  const Point mean(int k) const noexcept { return means_.col(k); }
  std::int64_t samples(int k) const noexcept { return samples_(k); }
  const Eigen::Matrix<double, D, K>& means() const noexcept { return means_; }

  // Raw access for serialisation.
  Eigen::Matrix<double, D, K>& raw_means() noexcept { return means_; }
  Eigen::Matrix<std::int64_t, K, 1>& raw_samples() noexcept { return samples_; }
  void set_count(int c) noexcept { count_ = c; }

 private:
  Eigen::Matrix<double, D, K> means_ = Eigen::Matrix<double, D, K>::Zero();
  Eigen::Matrix<std::int64_t, K, 1> samples_ = Eigen::Matrix<std::int64_t, K, 1>::Zero();
  int count_ = 0;
};

}  // namespace ogpoe
