#include "exact_gp.hpp"

#include <chrono>
#include <cmath>
#include <memory>

#include "ogpoe/lbfgsb.hpp"
#include "sarcos_data.hpp"

namespace sarcos {
namespace {

constexpr int kD = kInputs;
constexpr int kTheta = kD + 2;  // log sf2, log ell_1..D, log sn2

Eigen::MatrixXd se_kernel(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const Eigen::VectorXd& inv_ell, double sf2) {
  const Eigen::MatrixXd As = A * inv_ell.asDiagonal();
  const Eigen::MatrixXd Bs = B * inv_ell.asDiagonal();
  Eigen::MatrixXd K = -2.0 * As * Bs.transpose();
  K.colwise() += As.rowwise().squaredNorm();
  K.rowwise() += Bs.rowwise().squaredNorm().transpose();
  return sf2 * (-0.5 * K.array().max(0.0)).exp().matrix();
}

// Negative log marginal likelihood and its gradient in log parameters (GPML eq. 5.9).
struct Nlml {
  const Eigen::MatrixXd* X;
  const Eigen::VectorXd* y;
  int evaluations = 0;
  double operator()(const Eigen::Matrix<double, kTheta, 1>& t,
                    Eigen::Matrix<double, kTheta, 1>& g) {
    ++evaluations;
    const long n = X->rows();
    const double sf2 = std::exp(t(0)), sn2 = std::exp(t(kD + 1));
    const Eigen::VectorXd inv_ell = (-t.segment<kD>(1)).array().exp();
    const Eigen::MatrixXd Kf = se_kernel(*X, *X, inv_ell, sf2);
    Eigen::MatrixXd Ky = Kf;
    Ky.diagonal().array() += sn2 + 1e-8 * sf2;
    Eigen::LLT<Eigen::MatrixXd> llt(Ky);
    if (llt.info() != Eigen::Success) {
      g.setZero();
      return std::numeric_limits<double>::quiet_NaN();
    }
    const Eigen::VectorXd alpha = llt.solve(*y);
    const Eigen::MatrixXd& L = llt.matrixLLT();
    const double logdet = 2.0 * L.diagonal().array().log().sum();
    const double f =
        0.5 * y->dot(alpha) + 0.5 * logdet + 0.5 * static_cast<double>(n) * std::log(2.0 * M_PI);
    // W = K^-1 - alpha alpha^T; dNLML/dtheta = 1/2 tr(W dK/dtheta).
    Eigen::MatrixXd W = Eigen::MatrixXd::Identity(n, n);
    llt.solveInPlace(W);
    W.noalias() -= alpha * alpha.transpose();
    const Eigen::MatrixXd WK = W.cwiseProduct(Kf);
    g(0) = 0.5 * WK.sum();
    g(kD + 1) = 0.5 * sn2 * W.trace();
    for (int d = 0; d < kD; ++d) {
      const Eigen::VectorXd xd = X->col(d) * inv_ell(d);
      // dK/dlog ell_d = K .* (x_d - x_d')^2 / ell_d^2
      const Eigen::VectorXd sq = xd.array().square();
      double s = 0.0;
      for (long j = 0; j < n; ++j)
        s += (WK.col(j).array() * (sq.array() + sq(j) - 2.0 * xd(j) * xd.array())).sum();
      g(1 + d) = 0.5 * s;
    }
    return f;
  }
};

}  // namespace

ExactGpFit fit_exact_gp(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const ExactGpFit& start,
                        int max_evaluations) {
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::Matrix<double, kTheta, 1> x, lo, hi;
  x(0) = start.log_sf2;
  x.segment<kD>(1) = start.log_ell;
  x(kD + 1) = start.log_sn2;
  lo.setConstant(std::log(1e-2));
  hi.setConstant(std::log(1e3));
  lo(0) = std::log(1e-2);
  hi(0) = std::log(1e2);
  lo(kD + 1) = std::log(1e-6);
  hi(kD + 1) = std::log(1.0);
  Nlml obj{&X, &y};
  ExactGpFit out = start;
  if (max_evaluations > 1) {
    auto opt = std::make_unique<ogpoe::Lbfgsb<kTheta>>();
    ogpoe::LbfgsbOptions o;
    o.max_evaluations = max_evaluations;
    o.max_iterations = max_evaluations;
    const ogpoe::LbfgsbResult r = opt->minimize(obj, x, lo, hi, o);
    out.nlml = r.f;
  } else {
    Eigen::Matrix<double, kTheta, 1> g;
    out.nlml = obj(x, g);
  }
  out.log_sf2 = x(0);
  out.log_ell = x.segment<kD>(1);
  out.log_sn2 = x(kD + 1);
  out.evaluations = obj.evaluations;
  out.fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

Eigen::MatrixXd predict_exact_gp(const ExactGpFit& h, const Eigen::MatrixXd& X,
                                 const Eigen::MatrixXd& Y, const Eigen::MatrixXd& Xs) {
  const double sf2 = std::exp(h.log_sf2), sn2 = std::exp(h.log_sn2);
  const Eigen::VectorXd inv_ell = (-h.log_ell).array().exp();
  Eigen::MatrixXd Ky = se_kernel(X, X, inv_ell, sf2);
  Ky.diagonal().array() += sn2 + 1e-8 * sf2;
  Eigen::LLT<Eigen::MatrixXd> llt(Ky);
  const Eigen::MatrixXd alpha = llt.solve(Y);
  return se_kernel(Xs, X, inv_ell, sf2) * alpha;
}

}  // namespace sarcos
