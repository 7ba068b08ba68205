#include "online_evidence_reference.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

namespace ogpoe::test {

// With Lambda = blockdiag(P_a, I / sn2) and eta = [H_a; y / sn2]:
//   log Z = C_a - n/2 log(2 pi sn2) - |y|^2 / (2 sn2) - 1/2 log|I + S K S|
//           + 1/2 eta' (K^-1 + Lambda)^-1 eta,   S = Lambda^(1/2),
// (K^-1 + Lambda)^-1 = K - K S (I + S K S)^-1 S K, so K need not be invertible.
long double exact_online_log_evidence(const Eigen::MatrixXd& Kd, const Eigen::MatrixXd& Pa,
                                      const Eigen::VectorXd& Ha, double Ca,
                                      const Eigen::VectorXd& y, double sn2_d, bool& factorised) {
  using LMat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  using LVec = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
  const Eigen::Index M = Pa.rows(), n = y.size(), N = M + n;
  const LMat K = Kd.cast<long double>();
  const long double sn2 = static_cast<long double>(sn2_d);
  // S = Lambda^(1/2): symmetric square root of P_a (round-off negatives clamped), then 1/sn.
  const LMat PaL = Pa.cast<long double>();
  Eigen::SelfAdjointEigenSolver<LMat> es(0.5L * (PaL + PaL.transpose()));
  const LVec ev = es.eigenvalues().cwiseMax(0.0L).cwiseSqrt();
  LMat S = LMat::Zero(N, N);
  S.topLeftCorner(M, M) = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
  S.bottomRightCorner(n, n).diagonal().setConstant(1.0L / std::sqrt(sn2));
  LVec eta(N);
  eta.head(M) = Ha.cast<long double>();
  eta.tail(n) = y.cast<long double>() / sn2;
  const LMat B = LMat::Identity(N, N) + S * K * S;
  const Eigen::LLT<LMat> llt(B);
  factorised = llt.info() == Eigen::Success;
  const LMat L = llt.matrixL();
  const LVec Ke = K * eta;
  const LVec w = L.triangularView<Eigen::Lower>().solve(S * Ke);
  const long double quad = eta.dot(Ke) - w.squaredNorm();
  const long double logdet = 2.0L * L.diagonal().array().log().sum();
  const long double yy = y.cast<long double>().squaredNorm();
  const long double kLog2Pi = 1.8378770664093454836L;
  return static_cast<long double>(Ca) -
         0.5L * static_cast<long double>(n) * (kLog2Pi + std::log(sn2)) - 0.5L * yy / sn2 -
         0.5L * logdet + 0.5L * quad;
}

double symmetric_condition_number(const Eigen::MatrixXd& K) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(K).eigenvalues();
  return ev(ev.size() - 1) / std::fmax(ev(0), 1e-300);
}

}  // namespace ogpoe::test
