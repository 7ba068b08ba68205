// The global expert (docs/model.md, "The global expert"; docs/math.md 8, eqs. G1-G6): one sparse
// GP over the whole input space, beside the local experts and fused with them by the same rule.
// Local experts see only their cluster. When the map is smooth on scales far beyond the cluster
// radius (a simulated arm's torques: fitted lengthscales 4-12 standardised units against
// lambda 1.5), an input off the training trajectories is predicted from the few samples of one
// cluster, while the whole stream carries information about it.
//
// It is built by the reservoir fit (sparse_gp/reservoir_fit.hpp), off the update path: Titsias'
// posterior on the reservoir rows (a uniform sample of the stream) under a theta fitted without
// the local experts' 2 lambda lengthscale cap, with Z chosen among the rows by greedy pivoted
// Cholesky (G1). Summing every later sample into it as well was measured and is worse: a
// trajectory-ordered stream then outweighs the uniform sample (docs/results/robots.md).
// GlobalPredictor is what the model, its snapshots and its blobs hold; GlobalExpertBuilder is
// the builder's scratch, in the caller's fit workspace. Plain arrays (G x G is above Eigen's
// fixed-size limit at G = 256), no heap.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "ogpoe/cholesky.hpp"
#include "ogpoe/register_gemv.hpp"
#include "ogpoe/se_ard_kernel.hpp"
#include "ogpoe/sparse_gp/types.hpp"
#include "ogpoe/status.hpp"

namespace ogpoe {

namespace detail {
/// v = L^-1 v in place, L lower triangular (m x m, column stride `stride`), by columns.
inline void forward_substitute(const double* __restrict L, int m, int stride,
                               double* __restrict v) noexcept {
  for (int j = 0; j < m; ++j) {
    const double* col = L + static_cast<std::ptrdiff_t>(j) * stride;
    const double vj = v[j] / col[j];
    v[j] = vj;
    for (int i = j + 1; i < m; ++i) v[i] -= col[i] * vj;
  }
}
/// v = L^-T v in place.
inline void back_substitute(const double* __restrict L, int m, int stride,
                            double* __restrict v) noexcept {
  for (int j = m - 1; j >= 0; --j) {
    const double* col = L + static_cast<std::ptrdiff_t>(j) * stride;
    double s = v[j];
    for (int i = j + 1; i < m; ++i) s -= col[i] * v[i];
    v[j] = s / col[j];
  }
}
/// sum a_i b_i in two vector accumulators of the target's width (kGemvLanes): GCC does not
/// vectorise a floating-point reduction by itself (it would reorder the sum), and the
/// predictor's quadratic form is m dot products (measured: 14.2 us per prediction at m = 256,
/// D = 21 with the plain loop).
inline double dot(const double* a, const double* b, int n) noexcept {
  int i = 0;
  double s = 0.0;
#if defined(__GNUC__) || defined(__clang__)
  if constexpr (kGemvLanes > 1) {
    constexpr int L = kGemvLanes;
    using Vec = double __attribute__((vector_size(8 * L)));
    Vec acc0 = Vec{}, acc1 = Vec{};
    for (; i + 2 * L <= n; i += 2 * L) {
      Vec x0, y0, x1, y1;
      std::memcpy(&x0, a + i, sizeof x0);
      std::memcpy(&y0, b + i, sizeof y0);
      std::memcpy(&x1, a + i + L, sizeof x1);
      std::memcpy(&y1, b + i + L, sizeof y1);
      acc0 += x0 * y0;
      acc1 += x1 * y1;
    }
    const Vec acc = acc0 + acc1;
    for (int r = 0; r < L; ++r) s += acc[r];
  }
#endif
  for (; i < n; ++i) s += a[i] * b[i];
  return s;
}
/// Offset of column j in an m x m lower triangle packed by columns.
constexpr std::ptrdiff_t packed_column(int j, int m) noexcept {
  return static_cast<std::ptrdiff_t>(j) * m - static_cast<std::ptrdiff_t>(j) * (j - 1) / 2;
}
}  // namespace detail

/// The global expert as a real-time reader needs it: trivially copyable, O(m D + m^2 / 2) per
/// prediction (eqs. G5, G6).
template <int D, int G, int R>
struct GlobalPredictor {
  static constexpr int kPacked = G * (G + 1) / 2;
  int count = 0;  ///< inducing inputs in use, m <= G (0: no global expert)
  double log_sf2 = 0.0;
  double log_sn2 = 0.0;
  double log_ell[static_cast<std::size_t>(D)] = {};
  // Derived from the above (restore()).
  double signal_variance = 1.0;
  double noise_variance = 1.0;
  double inverse_lengthscale[static_cast<std::size_t>(D)] = {};
  double Zt_scaled[static_cast<std::size_t>(G * D)] = {};  ///< (diag(1/l) Z)', G x D
  double Z_scaled_sq[static_cast<std::size_t>(G)] = {};
  double alpha[static_cast<std::size_t>(G * R)] = {};  ///< G x R (eq. G5)
  /// C = K_uu^-1 - A^-1 (eq. G6), lower triangle of m x m packed by columns.
  double C[static_cast<std::size_t>(kPacked)] = {};

  bool active() const noexcept { return count > 0; }

  /// Latent prediction at a scaled input; the prior while inactive.
  template <class DX>
  GpPrediction<R> predict(const Eigen::MatrixBase<DX>& x) const noexcept {
    GpPrediction<R> out;
    out.prior_variance = signal_variance;
    out.noise_variance = noise_variance;
    out.latent_variance = signal_variance;
    const int m = count;
    if (m <= 0) return out;
    const Eigen::Matrix<double, D, 1> xs =
        x.cwiseProduct(Eigen::Map<const Eigen::Matrix<double, D, 1>>(inverse_lengthscale));
    double k[static_cast<std::size_t>(G)];
    for (int j = 0; j < m; ++j) k[j] = 0.0;
    for (int d = 0; d < D; ++d) {
      const double* zc = Zt_scaled + static_cast<std::ptrdiff_t>(d) * G;
      const double xd = xs(d);
      for (int j = 0; j < m; ++j) k[j] += zc[j] * xd;
    }
    const double xx = xs.squaredNorm();
    for (int j = 0; j < m; ++j) {
      const double r2 = std::fmax(Z_scaled_sq[j] + xx - 2.0 * k[j], 0.0);
      k[j] = std::exp(std::fmax(log_sf2 - 0.5 * r2, kKernelLogFloor));
    }
    for (int r = 0; r < R; ++r)
      out.mean(r) = detail::dot(alpha + static_cast<std::ptrdiff_t>(r) * G, k, m);
    // k' C k from the packed lower triangle: sum_j k_j (C_jj k_j + 2 sum_{i>j} C_ij k_i).
    double quad = 0.0;
    for (int j = 0; j < m; ++j) {
      const double* col = C + detail::packed_column(j, m);  // col[0] is C_jj
      quad += k[j] * (col[0] * k[j] + 2.0 * detail::dot(col + 1, k + j + 1, m - j - 1));
    }
    out.latent_variance = std::fmax(signal_variance - quad, 1e-12 * signal_variance);
    return out;
  }

  /// The derived fields from count, theta and the scaled inducing inputs' first m rows.
  void restore() noexcept {
    signal_variance = std::exp(log_sf2);
    noise_variance = std::exp(log_sn2);
    for (int d = 0; d < D; ++d) inverse_lengthscale[d] = std::exp(-log_ell[d]);
    for (int j = 0; j < G; ++j) {
      double s = 0.0;
      for (int d = 0; d < D; ++d) {
        if (j >= count) Zt_scaled[d * G + j] = 0.0;
        s += Zt_scaled[d * G + j] * Zt_scaled[d * G + j];
      }
      Z_scaled_sq[j] = s;
    }
  }

  /// The serialised fields (the model's visitors): count, theta, and of Z / l, alpha and C
  /// what the m inducing inputs use. The visitor takes m from the blob also in the dry run of a
  /// load, which stores nothing (v.last_count), and rejects m > G.
  template <class V>
  void visit(V& v) noexcept {
    v.bounded_i32(count, G);
    const int m = v.last_count;
    v.f64(log_sf2);
    v.f64(log_sn2);
    v.span(log_ell, D);
    for (int d = 0; d < D; ++d) v.span(Zt_scaled + static_cast<std::ptrdiff_t>(d) * G, m);
    for (int r = 0; r < R; ++r) v.span(alpha + static_cast<std::ptrdiff_t>(r) * G, m);
    v.span(C, m * (m + 1) / 2);
  }
};

/// Builds a GlobalPredictor from at most N rows (the reservoir fit's job owns one).
template <int D, int G, int R, int N>
class GlobalExpertBuilder {
 public:
  static_assert(G >= 1 && N >= G, "capacities must be positive, G at most the rows");
  using Predictor = GlobalPredictor<D, G, R>;

  /// Titsias' posterior under theta on n rows (X: D x n scaled inputs, Y: R x n targets,
  /// column-major) with Z the greedy selection among the rows (G1): K_uu + jitter sf2 I = L_uu
  /// L_uu', B = I + V V' / sn2 with V = L_uu^-1 K_uf (G2), then alpha (G5) and C (G6) into `out`.
  /// The selection ends where a row's residual prior variance is below `threshold` x sn2 (it
  /// would add nothing the noise does not hide). `out` is written only on success;
  /// InvalidArgument (n, a non-finite theta or row) or CholeskyFailed otherwise.
  Status build(const GpHyperparameters<D>& theta, const double* X, const double* Y, int n,
               double jitter_relative, Predictor& out, double threshold = 1e-3) noexcept {
    if (n < 1 || n > N || X == nullptr || Y == nullptr) return Status::InvalidArgument;
    const SeArdKernel<D>& kern = theta.kernel;
    const double sf2 = kern.signal_variance();
    const double sn2 = theta.noise_variance();
    if (!std::isfinite(sf2) || !(sn2 > 0.0) || !std::isfinite(sn2) || !kern.log_ell.allFinite())
      return Status::InvalidArgument;
    for (int i = 0; i < n * D; ++i)
      if (!std::isfinite(X[i])) return Status::InvalidArgument;
    for (int i = 0; i < n * R; ++i)
      if (!std::isfinite(Y[i])) return Status::InvalidArgument;
    const Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>> Xr(X, D, n);
    const int m = select(kern, Xr, n, std::fmax(threshold * sn2, 1e-10 * sf2));
    if (m == 0) return Status::InvalidArgument;
    // L_uu (G1).
    for (int j = 0; j < m; ++j)
      for (int i = j; i < m; ++i)
        Luu_[j * G + i] = kern(Z_.col(i), Z_.col(j)) + (i == j ? jitter_relative * sf2 : 0.0);
    if (!cholesky_in_place(Map(Luu_, m))) return Status::CholeskyFailed;
    // L_B by rank-one updates, r = V y / sn2 (G2).
    std::memset(LB_, 0, sizeof LB_);
    for (int j = 0; j < m; ++j) LB_[j * G + j] = 1.0;
    std::memset(r_, 0, sizeof r_);
    const double inv_sn = 1.0 / std::sqrt(sn2);
    for (int s = 0; s < n; ++s) {
      for (int j = 0; j < m; ++j) v_[j] = kern(Z_.col(j), Xr.col(s));
      detail::forward_substitute(Luu_, m, G, v_);
      for (int r = 0; r < R; ++r) {
        const double y = Y[static_cast<std::ptrdiff_t>(s) * R + r] / sn2;
        for (int j = 0; j < m; ++j) r_[r * G + j] += v_[j] * y;
      }
      for (int j = 0; j < m; ++j) v_[j] *= inv_sn;
      rank_one_update(LB_, m, v_);
    }
    // C = L_uu^-T (I - B^-1) L_uu^-1 = Li' Li - W' W with Li = L_uu^-1, W = L_B^-1 Li (G6): the
    // columns of Li and W by substitution (lower triangular, so column j starts at row j). Li
    // takes the selection's factor storage (G x N >= G x G: G <= N), which is no longer needed.
    double* const Li = factor_;
    for (int j = 0; j < m; ++j) {
      double* li = Li + static_cast<std::ptrdiff_t>(j) * G;
      double* w = W_ + static_cast<std::ptrdiff_t>(j) * G;
      for (int i = 0; i < m; ++i) li[i] = i == j ? 1.0 : 0.0;
      detail::forward_substitute(Luu_, m, G, li);
      for (int i = 0; i < m; ++i) w[i] = li[i];
      detail::forward_substitute(LB_, m, G, w);
    }
    for (int j = 0; j < m; ++j) {
      double* col = out.C + detail::packed_column(j, m);
      const double* lj = Li + static_cast<std::ptrdiff_t>(j) * G;
      const double* wj = W_ + static_cast<std::ptrdiff_t>(j) * G;
      for (int i = j; i < m; ++i) {
        const double* li = Li + static_cast<std::ptrdiff_t>(i) * G;
        const double* wi = W_ + static_cast<std::ptrdiff_t>(i) * G;
        double s = 0.0;
        for (int t = i; t < m; ++t) s += li[t] * lj[t] - wi[t] * wj[t];  // rows below max(i, j)
        col[i - j] = s;
      }
    }
    // alpha = L_uu^-T L_B^-T L_B^-1 r (G5).
    for (int r = 0; r < R; ++r) {
      double* a = out.alpha + static_cast<std::ptrdiff_t>(r) * G;
      for (int j = 0; j < G; ++j) a[j] = j < m ? r_[r * G + j] : 0.0;
      detail::forward_substitute(LB_, m, G, a);
      detail::back_substitute(LB_, m, G, a);
      detail::back_substitute(Luu_, m, G, a);
    }
    out.count = m;
    out.log_sf2 = kern.log_sf2;
    out.log_sn2 = theta.log_sn2;
    for (int d = 0; d < D; ++d) out.log_ell[d] = kern.log_ell(d);
    for (int j = 0; j < m; ++j)
      for (int d = 0; d < D; ++d) out.Zt_scaled[d * G + j] = Z_(d, j) * std::exp(-kern.log_ell(d));
    out.restore();
    return Status::Ok;
  }

 private:
  using MapL =
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>, 0, Eigen::OuterStride<>>;
  static MapL Map(double* data, int m) noexcept {
    return MapL(data, m, m, Eigen::OuterStride<>(G));
  }

  // Greedy pivoted Cholesky over the rows (as InducingSelector, with a stopping rule): Z_.
  template <class XR>
  int select(const SeArdKernel<D>& kern, const XR& Xr, int n, double floor) noexcept {
    for (int i = 0; i < n; ++i) {
      residual_[i] = kern.signal_variance();
      taken_[i] = 0;
    }
    int m = 0;
    for (; m < G; ++m) {
      int best = -1;
      double best_var = floor;
      for (int i = 0; i < n; ++i)
        if (taken_[i] == 0 && residual_[i] > best_var) {
          best = i;
          best_var = residual_[i];
        }
      if (best < 0) break;
      taken_[best] = 1;
      Z_.col(m) = Xr.col(best);
      const double inv_pivot = 1.0 / std::sqrt(best_var);
      double* row = factor_ + static_cast<std::ptrdiff_t>(m) * N;  // row m of the factor
      for (int i = 0; i < n; ++i) {
        double v = kern(Xr.col(best), Xr.col(i));
        for (int j = 0; j < m; ++j) v -= factor_[j * N + best] * factor_[j * N + i];
        row[i] = v * inv_pivot;
        residual_[i] -= row[i] * row[i];
      }
    }
    return m;
  }
  // L L' + v v' in place (the classic rotation-based rank-one update; v is overwritten).
  static void rank_one_update(double* L, int m, double* v) noexcept {
    for (int k = 0; k < m; ++k) {
      double* col = L + static_cast<std::ptrdiff_t>(k) * G;
      const double lkk = col[k];
      const double rkk = std::sqrt(lkk * lkk + v[k] * v[k]);
      const double c = rkk / lkk, s = v[k] / lkk;
      col[k] = rkk;
      const double inv_c = 1.0 / c;
      for (int i = k + 1; i < m; ++i) {
        col[i] = (col[i] + s * v[i]) * inv_c;
        v[i] = c * v[i] - s * col[i];
      }
    }
  }

  Eigen::Matrix<double, D, G> Z_ = Eigen::Matrix<double, D, G>::Zero();
  double Luu_[static_cast<std::size_t>(G * G)] = {};
  double LB_[static_cast<std::size_t>(G * G)] = {};
  double W_[static_cast<std::size_t>(G * G)] = {};
  double r_[static_cast<std::size_t>(G * R)] = {};
  double v_[static_cast<std::size_t>(G)] = {};
  double factor_[static_cast<std::size_t>(G) * static_cast<std::size_t>(N)] = {};
  double residual_[static_cast<std::size_t>(N)] = {};
  unsigned char taken_[static_cast<std::size_t>(N)] = {};
};

}  // namespace ogpoe
