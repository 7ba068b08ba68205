// Data-driven prior means for the learned (physics-free) CTR model. The OGPoE experts model
// y - m(q); a fresh expert far from its data predicts m(q), so m decides the first-pass error
// through unseen workspace (docs/results/ctr.md).
//  - Constant: the mean of the initial measurements (the paper's variant: constant prior mean).
//  - Linear: ordinary least squares of the tip on the scaled joints, y ~ W [1; (q - q0) / s],
//    from the normal equations (a ridge of 1e-9 per sample guards a singular Gram matrix).
//    Purely data-driven: no kinematics, no robot parameters.
// Both are fitted on the initial batch and then frozen: the experts hold y - m(q), so changing m
// later would move every prediction by the change, also where the experts have data (measured:
// a linear fit refreshed every 50 samples gave 21 mm error). Fitted on the near-home batch, the
// linear mean extrapolates a +-5 deg slope over +-180 deg: 0.89 mm in free space against 0.78 mm
// for the constant mean (docs/results/ctr.md). The RT thread never reads the training side's
// copy: a model copies its MeanParams into its snapshot.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace ogpoe::ctr::experiments {

enum class LearnedMean { Constant, Linear };

inline constexpr int kMeanFeatures = 7;  // 1 + six scaled joints

/// The mean's parameters: plain data (trivially copyable), evaluated through MeanFunction.
struct MeanParams {
  double w[3][kMeanFeatures] = {};  ///< tip [mm] = w * phi(q)
  double offset[6] = {};
  double inv_scale[6] = {1, 1, 1, 1, 1, 1};

  void features(const double* q, double* phi) const noexcept {
    phi[0] = 1.0;
    for (int j = 0; j < 6; ++j) phi[j + 1] = (q[j] - offset[j]) * inv_scale[j];
  }
  /// MeanFunction<6, 3>::Fn with context = const MeanParams*.
  static void evaluate(const double* q, double* out, const void* context) noexcept {
    const auto* p = static_cast<const MeanParams*>(context);
    double phi[kMeanFeatures];
    p->features(q, phi);
    for (int r = 0; r < 3; ++r) {
      double s = 0.0;
      for (int k = 0; k < kMeanFeatures; ++k) s += p->w[r][k] * phi[k];
      out[r] = s;
    }
  }
};

/// Accumulates the normal equations and produces MeanParams.
class MeanFitter {
 public:
  MeanFitter(LearnedMean kind, const double* offset, const double* scale) noexcept : kind_(kind) {
    for (int j = 0; j < 6; ++j) {
      params_.offset[j] = offset[j];
      params_.inv_scale[j] = 1.0 / scale[j];
    }
  }
  /// X: 6 x n, Y: 3 x n column-major (mm).
  void add(const double* X, const double* Y, int n) noexcept {
    for (int i = 0; i < n; ++i) {
      Eigen::Matrix<double, kMeanFeatures, 1> phi;
      params_.features(X + 6 * i, phi.data());
      const Eigen::Map<const Eigen::Vector3d> y(Y + 3 * i);
      gram_.noalias() += phi * phi.transpose();
      cross_.noalias() += y * phi.transpose();
      sum_y_ += y;
      ++count_;
    }
  }
  /// Recomputes the parameters from everything added so far.
  void refit() noexcept {
    if (count_ == 0) return;
    if (kind_ == LearnedMean::Constant) {
      const Eigen::Vector3d c = sum_y_ / static_cast<double>(count_);
      for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < kMeanFeatures; ++k) params_.w[r][k] = 0.0;
        params_.w[r][0] = c(r);
      }
      return;
    }
    Eigen::Matrix<double, kMeanFeatures, kMeanFeatures> g = gram_;
    g.diagonal().array() += 1e-9 * static_cast<double>(count_);
    const Eigen::LDLT<Eigen::Matrix<double, kMeanFeatures, kMeanFeatures>> ldlt(g);
    const Eigen::Matrix<double, kMeanFeatures, 3> w = ldlt.solve(cross_.transpose());
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < kMeanFeatures; ++k) params_.w[r][k] = w(k, r);
  }
  const MeanParams& params() const noexcept { return params_; }
  long count() const noexcept { return count_; }

 private:
  LearnedMean kind_;
  MeanParams params_;
  Eigen::Matrix<double, kMeanFeatures, kMeanFeatures> gram_ =
      Eigen::Matrix<double, kMeanFeatures, kMeanFeatures>::Zero();
  Eigen::Matrix<double, 3, kMeanFeatures> cross_ = Eigen::Matrix<double, 3, kMeanFeatures>::Zero();
  Eigen::Vector3d sum_y_ = Eigen::Vector3d::Zero();
  long count_ = 0;
};

}  // namespace ogpoe::ctr::experiments
