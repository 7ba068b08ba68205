// The online variational free energy of Bui, Nguyen & Turner (NeurIPS 2017, collapsed bound for
// regression) and its exact gradient. With no old posterior it is the batch bound of Titsias
// (2009). All equations (B1-B8 for the bound, G1-G9 for the gradient) are derived in docs/math.md;
// the comments name them. Notation: b = new inducing inputs Z (M), a = old inducing inputs Z_a (M),
// f = the batch (n <= MaxN inputs X, targets Y with R columns).
//
// Storage has room for MaxN columns; an evaluation touches only the batch's first n (blocks of
// fixed-size matrices: fixed maximum size, so no heap), and costs in proportion to n.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>

#include "ogpoe/cholesky.hpp"
#include "ogpoe/dense/products.hpp"
#include "ogpoe/se_ard_kernel.hpp"
#include "ogpoe/sparse_gp/types.hpp"
#include "ogpoe/status.hpp"

namespace ogpoe {

template <int D, int M, int R, int MaxN>
class OnlineBound {
 public:
  static_assert(MaxN >= 1, "batch capacity must be positive");
  using MatDM = Eigen::Matrix<double, D, M>;
  using MatDN = Eigen::Matrix<double, D, MaxN>;
  using MatMM = Eigen::Matrix<double, M, M>;
  using MatMN = Eigen::Matrix<double, M, MaxN>;
  using MatMR = Eigen::Matrix<double, M, R>;
  using MatNR = Eigen::Matrix<double, MaxN, R>;
  using VecD = Eigen::Matrix<double, D, 1>;

  /// Gradient of F with respect to the optimisation variables.
  struct Gradient {
    double log_sf2 = 0.0;
    VecD log_ell = VecD::Zero();
    double log_sn2 = 0.0;
    MatDM Z = MatDM::Zero();
  };

  /// The posterior implied by the last successful evaluate() (docs/math.md eqs. B6-B8, P1-P2).
  struct Posterior {
    MatMM P;            ///< S^-1 - K_bb^-1
    MatMR H;            ///< S^-1 m = K_bb^-1 c
    double const_term;  ///< R sum log diag L_D - 1/2 |u|^2
    MatMR alpha;        ///< A^-1 c
    MatMM Cvar;         ///< K_bb^-1 - A^-1
  };

  /// Copies a batch: X column-major D x n, Y column-major R x n (sample i's outputs contiguous).
  Status set_batch(const double* X, const double* Y, int n) noexcept {
    if (n < 1 || n > MaxN) return Status::InvalidArgument;
    X_.setZero();
    Yt_.setZero();
    for (int i = 0; i < n; ++i) {
      for (int d = 0; d < D; ++d) X_(d, i) = X[i * D + d];
      for (int r = 0; r < R; ++r) Yt_(i, r) = Y[i * R + r];
    }
    if (!X_.allFinite() || !Yt_.allFinite()) return Status::NonFiniteInput;
    n_ = n;
    return Status::Ok;
  }

  /// Subtracts a prior mean m(x) from the stored targets (hybrid mode).
  void subtract_mean(const MeanFunction<D, R>& mean) noexcept {
    if (!mean.active()) return;
    double m[static_cast<std::size_t>(R)];
    for (int i = 0; i < n_; ++i) {
      mean.evaluate(X_.col(i).data(), m);
      for (int r = 0; r < R; ++r) Yt_(i, r) -= m[r];
    }
  }

  /// The old posterior (Z_a, P_a, H_a, its constant); without it the bound is Titsias' bound.
  void set_old_posterior(const MatDM& Za, const MatMM& Pa, const MatMR& Ha, double c) noexcept {
    Za_ = Za;
    Pa_ = Pa;
    Ha_ = Ha;
    const_a_ = c;
    has_old_ = true;
    shared_inducing_ = false;  // set_shared_inducing after this call
  }
  /// Raises the old data's Gaussian pseudo-likelihood q_old(a) / p_old(a) to the power g in
  /// (0, 1] (forgetting, docs/math.md 6): its natural parameters P_a, H_a and its constant scale
  /// by g. P_a stays positive semi-definite, so every factorisation of the bound stays valid.
  void temper_old_posterior(double g) noexcept {
    Pa_ *= g;
    Ha_ *= g;
    const_a_ *= g;
  }
  void clear_old_posterior() noexcept {
    has_old_ = false;
    shared_inducing_ = false;
  }
  /// The new inducing inputs are the old ones, held fixed (frozen Z): u_b and u_a are then the
  /// same inducing variables, u = f(Z) + jitter noise, so their cross-covariance K_ba is K_bb
  /// *with* its jitter (docs/math.md 2, "Frozen inducing inputs"). Without this, K_ba = k(Z, Z)
  /// lacks the jitter that K_bb and K_aa carry, and every update shrinks the old information by
  /// (1 - eps/lambda_i)^2 along each eigenvector of K_aa: a frozen-Z stream no longer equals one
  /// batch fit at the same jitter. Only valid while Z == Z_a (the gradient in Z ignores the tie).
  void set_shared_inducing(bool shared) noexcept { shared_inducing_ = shared; }
  bool has_old_posterior() const noexcept { return has_old_; }

  int batch_size() const noexcept { return n_; }
  const MatDN& inputs() const noexcept { return X_; }
  const MatNR& targets() const noexcept { return Yt_; }
  const MatDM& old_inducing() const noexcept { return Za_; }

  /// F(theta, Z) (eq. B5) and, when grad != nullptr, its gradient (eqs. G1-G9). Returns false when
  /// a factorisation fails or a value is not finite; the workspace is then unspecified.
  ///
  /// Cost (docs/wcet.md 1.2): every product over the batch uses only its first n columns and the
  /// triangular factors enter through triangular products: about 8.2 M^3 + 2 M^2 n + 6 M^2 D +
  /// 2 M n D multiply-adds with the gradient, less without it.
  bool evaluate(const GpHyperparameters<D>& theta, const MatDM& Z, double jitter_relative,
                double& F, Gradient* grad) noexcept;

  /// The posterior of the last successful evaluate() (with or without the gradient). Uses the
  /// object's workspace (not the stack: M x M temporaries would make a large worker frame).
  void posterior(Posterior& out) noexcept;

 private:
  /// alpha = A^-1 c (P1), A'^-1 into Apinv_, Cvar = L_b^-T (I - A'^-1) L_b^-1 = K^-1 - A^-1 (P2);
  /// leaves tmpMM_ = I - A'^-1 (G1 continues from it).
  bool alpha_and_cvar(MatMR& alpha, MatMM& Cvar) noexcept;
  /// out = L_b^-T T L_b^-1 with triangular products (half the work of two general products).
  bool sandwich(const MatMM& T, MatMM& out) noexcept;

  MatDN X_ = MatDN::Zero();
  MatNR Yt_ = MatNR::Zero();
  int n_ = 0;
  MatDM Za_ = MatDM::Zero();
  MatMM Pa_ = MatMM::Zero();
  MatMR Ha_ = MatMR::Zero();
  double const_a_ = 0.0;
  bool has_old_ = false;
  bool shared_inducing_ = false;

  MatMM Kbb_, Lb_, Lbinv_, Gf_, G_, Kba_, Psia_, PsiaP_, LD_, LDinv_, Kaa_, Apinv_, Cvar_;
  MatMM Kbb_bar_, Kba_bar_, KbaP_, tmpMM_, tmpMM2_;
  MatMN Kbf_, Psif_, Kbf_bar_;
  MatMR C_, u_, alpha_, tmpMR_;
  MatNR resid_;
  // The level-3 kernels' packing buffers, sized for the largest operands of any product here
  // (the kernel adjoints' included): an lhs of up to max(M, D) x max(M, MaxN, R) (or its
  // transpose), an rhs of up to max(M, R) x max(M, MaxN).
  static constexpr int kWide = M > MaxN ? M : MaxN;
  dense::PackStorage<dense::lhs_pack(M > D ? M : D, kWide > R ? kWide : R),
                     dense::rhs_pack(M > R ? M : R, kWide)>
      pack_;
};

// Out of line (not implicitly inline): `extern template class OnlineBound<...>` in
// ogpoe/precompiled.hpp then keeps the shipped shapes out of every other translation unit.
// Every product goes through ogpoe/dense/products.hpp: the level-3 kernels (ogpoe/dense/level3.hpp,
// compiled once for all shapes), or at small fixed sizes (M <= 20) Eigen's fixed-size
// expressions. A kernel fails only on a shape or buffer mismatch, which this class rules out by
// construction, and evaluate() then reports failure like a failed factorisation.
template <int D, int M, int R, int MaxN>
bool OnlineBound<D, M, R, MaxN>::evaluate(const GpHyperparameters<D>& theta, const MatDM& Z,
                                          double jitter_relative, double& F,
                                          Gradient* grad) noexcept {
  using dense::Op;
  using Eigen::StrictlyUpper;
  constexpr Op kN = Op::Plain;
  constexpr Op kT = Op::Transposed;
  const dense::PackBuffers pack = pack_.buffers();
  const SeArdKernel<D>& kern = theta.kernel;
  const double sf2 = kern.signal_variance();
  const double sn2 = theta.noise_variance();
  const double isn2 = 1.0 / sn2;
  const double isn = std::sqrt(isn2);
  const double n = static_cast<double>(n_);
  constexpr double Rd = static_cast<double>(R);
  constexpr double kLog2Pi = 1.8378770664093453;
  // The batch: the first n_ columns (rows of Y). Blocks of fixed-size storage keep a fixed
  // maximum size, so no heap.
  const auto X = X_.leftCols(n_);
  const auto Y = Yt_.topRows(n_);
  auto Kbf = Kbf_.leftCols(n_);
  auto Psif = Psif_.leftCols(n_);
  bool ok = true;

  // B1: K_bb + jitter, its Cholesky factor and inverse factor (lower triangular).
  kern.cross(Z, Z, Kbb_);
  Kbb_.diagonal().array() += jitter_relative * sf2;
  Lb_ = Kbb_;
  if (!cholesky_in_place(Lb_)) return false;
  Lbinv_.setIdentity();
  ok &= dense::triangular_solve(Lb_, Lbinv_, pack);

  // B2: Psi_f = L_b^-1 K_bf / sn, G = Psi_f Psi_f' (+ Psi_a P_a Psi_a').
  kern.cross(Z, X, Kbf);
  ok &= dense::triangular_product<kN>(1.0, Lbinv_, Kbf, Psif, pack);
  Psif *= isn;
  // Symmetric rank-n update: half the work of the general product.
  Gf_.setZero();
  ok &= dense::rank_update(1.0, Psif, Gf_, pack);
  Gf_.template triangularView<StrictlyUpper>() = Gf_.transpose();
  G_ = Gf_;
  ok &= dense::product<kN, kN>(isn2, Kbf, Y, 0.0, C_, pack);  // B3
  // c = K_bf Y / sn2 + K_ba H_a
  if (has_old_) {
    if (shared_inducing_) {
      Kba_ = Kbb_;  // the same variables: Cov(u_b, u_a) = K_bb + jitter (set_shared_inducing)
    } else {
      kern.cross(Z, Za_, Kba_);
    }
    ok &= dense::triangular_product<kN>(1.0, Lbinv_, Kba_, Psia_, pack);
    ok &= dense::product<kN, kN>(1.0, Psia_, Pa_, 0.0, PsiaP_, pack);
    ok &= dense::product<kN, kT>(1.0, PsiaP_, Psia_, 1.0, G_, pack);
    ok &= dense::product<kN, kN>(1.0, Kba_, Ha_, 1.0, C_, pack);
  }
  // B4: A' = I + G = L_b^-1 A L_b^-T, L_D = chol(A'), u = L_D^-1 L_b^-1 c.
  LD_ = G_;
  LD_.diagonal().array() += 1.0;
  if (!ok || !cholesky_in_place(LD_)) return false;
  LDinv_.setIdentity();
  ok &= dense::triangular_solve(LD_, LDinv_, pack);
  ok &= dense::triangular_product<kN>(1.0, Lbinv_, C_, tmpMR_, pack);
  ok &= dense::triangular_product<kN>(1.0, LDinv_, tmpMR_, u_, pack);
  if (!ok) return false;

  // B5: the bound.
  const double log_det_LD = LD_.diagonal().array().log().sum();
  const double yy = Y.squaredNorm();
  const double trace_Gf = Gf_.trace();
  F = -0.5 * n * Rd * (kLog2Pi + theta.log_sn2) - 0.5 * isn2 * yy - Rd * log_det_LD +
      0.5 * u_.squaredNorm() - 0.5 * Rd * isn2 * n * sf2 + 0.5 * Rd * trace_Gf;
  if (has_old_) {
    // K_aa: the prior covariance of the old inducing values under the current theta. The
    // jitter is a device of the K_bb factorisation only (docs/math.md 2): a jitter here would add
    // -R/2 eps sf2 tr(P_a) to F, a spurious pull on sf2 that grows with the old precision P_a
    // (huge when the old K_aa was ill-conditioned). With shared (frozen) inducing variables
    // K_aa = K_ab = K_bb with its jitter, and the trace term vanishes as it must.
    if (shared_inducing_) {
      Kaa_ = Kbb_;
    } else {
      kern.cross(Za_, Za_, Kaa_);
    }
    // tr(P_a Q_aa) with Q_aa = Psi_a' Psi_a: by cyclicity tr(Psi_a P_a Psi_a') = <Psi_a P_a,
    // Psi_a>.
    const double trace_PaQaa = PsiaP_.cwiseProduct(Psia_).sum();
    F += -0.5 * Rd * (Pa_.cwiseProduct(Kaa_).sum() - trace_PaQaa) + const_a_;
  }
  if (!std::isfinite(F)) return false;
  if (grad == nullptr) return true;

  // Posterior quantities (the gradient's building blocks); leaves tmpMM_ = I - A'^-1.
  if (!alpha_and_cvar(alpha_, Cvar_)) return false;

  // G1: dF/dK_bb = R/2 (Cvar - P_new) - 1/2 alpha alpha', with
  // Cvar - P_new = L_b^-T (I - A'^-1 - G) L_b^-1 (B6): one sandwich instead of two.
  tmpMM_ -= G_;
  ok &= sandwich(tmpMM_, Kbb_bar_);
  Kbb_bar_ *= 0.5 * Rd;
  ok &= dense::product<kN, kT>(-0.5, alpha_, alpha_, 1.0, Kbb_bar_, pack);
  // G2: residual E = Y - K_fb alpha; dF/dK_bf = (R Cvar K_bf + alpha E') / sn2.
  auto resid = resid_.topRows(n_);
  auto Kbf_bar = Kbf_bar_.leftCols(n_);
  resid = Y;
  ok &= dense::product<kT, kN>(-1.0, Kbf, alpha_, 1.0, resid, pack);
  ok &= dense::product<kN, kN>(Rd, Cvar_, Kbf, 0.0, Kbf_bar, pack);
  ok &= dense::product<kN, kT>(1.0, alpha_, resid, 1.0, Kbf_bar, pack);
  Kbf_bar *= isn2;

  grad->log_sf2 = 0.0;
  grad->log_ell.setZero();
  grad->Z.setZero();
  Eigen::MatrixBase<MatDM>* gZ = &grad->Z;
  Eigen::MatrixBase<MatDM>* no_dm = nullptr;
  // K_bb = k(Z, Z): its symmetric adjoint (K5) gives dF/dZ from both arguments at once.
  ok &= kern.self_adjoint(Z, Kbb_, Kbb_bar_, grad->log_sf2, grad->log_ell, gZ, pack);
  ok &= kern.cross_adjoint(Z, X, Kbf, Kbf_bar, grad->log_sf2, grad->log_ell, gZ,
                           static_cast<Eigen::MatrixBase<MatDN>*>(nullptr), pack);
  // G3: the diagonal k_ff = sf2 enters through -R/(2 sn2) n sf2.
  grad->log_sf2 += -0.5 * Rd * isn2 * n * sf2;
  if (has_old_) {
    // G4: dF/dK_ba = R Cvar K_ba P_a + alpha (H_a - P_a K_ab alpha)'; K_ba P_a = L_b Psi_a P_a.
    ok &= dense::triangular_product<kN>(1.0, Lb_, PsiaP_, KbaP_, pack);
    ok &= dense::product<kN, kN>(Rd, Cvar_, KbaP_, 0.0, Kba_bar_, pack);
    tmpMR_ = Ha_;
    ok &= dense::product<kT, kN>(-1.0, KbaP_, alpha_, 1.0, tmpMR_, pack);
    ok &= dense::product<kN, kT>(1.0, alpha_, tmpMR_, 1.0, Kba_bar_, pack);
    ok &= kern.cross_adjoint(Z, Za_, Kba_, Kba_bar_, grad->log_sf2, grad->log_ell, gZ, no_dm, pack);
    // G5: dF/dK_aa = -R/2 P_a (theta only: Z_a is fixed).
    tmpMM_ = -0.5 * Rd * Pa_;
    ok &= kern.self_adjoint(Za_, Kaa_, tmpMM_, grad->log_sf2, grad->log_ell, no_dm, pack);
  }
  // G6: dF/dlog sn2 = sn2 dF/dsn2.
  const double dF_dsn2 = -0.5 * n * Rd * isn2 + 0.5 * isn2 * isn2 * resid.squaredNorm() +
                         0.5 * Rd * isn2 * (Apinv_.cwiseProduct(Gf_).sum() - trace_Gf) +
                         0.5 * Rd * isn2 * isn2 * n * sf2;
  grad->log_sn2 = sn2 * dF_dsn2;
  return ok && std::isfinite(grad->log_sf2) && std::isfinite(grad->log_sn2) &&
         grad->log_ell.allFinite() && grad->Z.allFinite();
}

template <int D, int M, int R, int MaxN>
void OnlineBound<D, M, R, MaxN>::posterior(Posterior& out) noexcept {
  using dense::Op;
  const dense::PackBuffers pack = pack_.buffers();
  // S^-1 - K^-1 = L_b^-T G L_b^-1                                                         (B6)
  sandwich(G_, out.P);
  tmpMM_ = out.P.transpose();
  out.P += tmpMM_;
  out.P *= 0.5;
  dense::triangular_product<Op::Plain>(1.0, Lbinv_, C_, tmpMR_, pack);
  dense::triangular_product<Op::Transposed>(1.0, Lbinv_, tmpMR_, out.H, pack);  // (B7)
  out.const_term =
      static_cast<double>(R) * LD_.diagonal().array().log().sum() - 0.5 * u_.squaredNorm();  // (B8)
  alpha_and_cvar(out.alpha, out.Cvar);
  tmpMM_ = out.Cvar.transpose();
  out.Cvar += tmpMM_;
  out.Cvar *= 0.5;
}

template <int D, int M, int R, int MaxN>
bool OnlineBound<D, M, R, MaxN>::alpha_and_cvar(MatMR& alpha, MatMM& Cvar) noexcept {
  constexpr dense::Op kT = dense::Op::Transposed;
  const dense::PackBuffers pack = pack_.buffers();
  bool ok = dense::triangular_product<kT>(1.0, LDinv_, u_, tmpMR_, pack);
  ok &= dense::triangular_product<kT>(1.0, Lbinv_, tmpMR_, alpha, pack);
  ok &= dense::triangular_product<kT>(1.0, LDinv_, LDinv_, Apinv_, pack);
  tmpMM_ = MatMM::Identity() - Apinv_;
  return ok && sandwich(tmpMM_, Cvar);
}

template <int D, int M, int R, int MaxN>
bool OnlineBound<D, M, R, MaxN>::sandwich(const MatMM& T, MatMM& out) noexcept {
  const dense::PackBuffers pack = pack_.buffers();
  bool ok = dense::triangular_product_right(1.0, T, Lbinv_, tmpMM2_, pack);
  ok &= dense::triangular_product<dense::Op::Transposed>(1.0, Lbinv_, tmpMM2_, out, pack);
  return ok;
}

}  // namespace ogpoe
