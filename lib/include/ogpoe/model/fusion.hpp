// Fusion of the experts' predictions (OGPoE paper, Section III-B, and the baselines it compares
// with). Each expert i gives a latent mean mu_i (R outputs), latent variance V_i, prior variance
// s_i (= sf2_i) and noise variance n_i. All rules below are allocation-free and O(K R).
//   gPoE  (eq. 3, Cao & Fleet 2014): beta_i = 1/2 (log s_i - log V_i), normalised to sum 1;
//         V^-1 = sum beta_i V_i^-1, mu = V sum beta_i V_i^-1 mu_i.
//   PoE:  beta_i = 1 (unnormalised product).
//   BCM   (Tresp 2000) and rBCM (Deisenroth & Ng 2015): V^-1 = sum beta_i (V_i^-1 - s_i^-1) + s^-1
//         with beta_i = 1 (BCM) or the entropy change (rBCM); s^-1 is the mean prior precision
//         (with equal priors this is the textbook sum beta_i V_i^-1 + (1 - sum beta_i) s^-1).
//   NLE:  the nearest local expert (cluster mean nearest to x).
//   MoE:  a mixture with gates g_i proportional to exp(-d_i^2 / (2 lambda^2)) (d_i: distance to the
//         cluster mean), normalised; mean sum g_i mu_i, variance sum g_i (V_i + mu_i^2) - mu^2.
// The predictive noise variance is fused with the same normalised weights.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace ogpoe {

enum class FusionRule { GPoE, PoE, BCM, RBCM, NLE, MoE };

constexpr const char* to_string(FusionRule f) noexcept {
  switch (f) {
    case FusionRule::GPoE:
      return "gpoe";
    case FusionRule::PoE:
      return "poe";
    case FusionRule::BCM:
      return "bcm";
    case FusionRule::RBCM:
      return "rbcm";
    case FusionRule::NLE:
      return "nle";
    case FusionRule::MoE:
      return "moe";
  }
  return "unknown";
}

/// The fused prediction of a model at one input.
template <int R>
struct FusedPrediction {
  Eigen::Matrix<double, R, 1> mean = Eigen::Matrix<double, R, 1>::Zero();
  double latent_variance = 0.0;
  double noise_variance = 0.0;
  double variance() const noexcept { return latent_variance + noise_variance; }
};

/// One expert's contribution, as the fusion rules see it.
template <int R>
struct ExpertOpinion {
  Eigen::Matrix<double, R, 1> mean;
  double latent_variance;
  double prior_variance;
  double noise_variance;
  double squared_distance;  ///< to the expert's cluster mean (scaled input space)
  /// Multiplies the expert's weight in the product rules (beta_i for gPoE and rBCM, 1 for PoE
  /// and BCM): the model gates the global expert with it (docs/math.md eq. F1).
  double weight = 1.0;
};

/// Fuses `count` opinions with `rule`. `lambda` is the DP-means radius (for MoE gates).
template <int R>
FusedPrediction<R> fuse(const ExpertOpinion<R>* ops, int count, FusionRule rule,
                        double lambda) noexcept {
  FusedPrediction<R> out;
  if (count <= 0) return out;
  if (rule == FusionRule::NLE || count == 1) {
    int best = 0;
    for (int i = 1; i < count; ++i)
      if (ops[i].squared_distance < ops[best].squared_distance) best = i;
    out.mean = ops[best].mean;
    out.latent_variance = ops[best].latent_variance;
    out.noise_variance = ops[best].noise_variance;
    return out;
  }
  if (rule == FusionRule::MoE) {
    // Gates relative to the nearest expert (avoids underflow of every gate far from the data).
    double dmin = ops[0].squared_distance;
    for (int i = 1; i < count; ++i) dmin = std::fmin(dmin, ops[i].squared_distance);
    const double inv = 1.0 / (2.0 * lambda * lambda);
    double gsum = 0.0, second = 0.0;
    for (int i = 0; i < count; ++i) gsum += std::exp(-(ops[i].squared_distance - dmin) * inv);
    for (int i = 0; i < count; ++i) {
      const double g = std::exp(-(ops[i].squared_distance - dmin) * inv) / gsum;
      out.mean += g * ops[i].mean;
      second += g * (ops[i].latent_variance + ops[i].mean.squaredNorm() / R);
      out.noise_variance += g * ops[i].noise_variance;
    }
    out.latent_variance = std::fmax(second - out.mean.squaredNorm() / R, 0.0);
    return out;
  }
  // Product rules, in one pass with one log per expert (log s_i - log V_i = log(s_i / V_i)): the
  // sums are accumulated with the unnormalised beta_i and normalised at the end, and the uniform
  // sums for gPoE's all-betas-vanish fallback are accumulated beside them.
  const bool entropy_weights = rule == FusionRule::GPoE || rule == FusionRule::RBCM;
  const bool bcm = rule == FusionRule::BCM || rule == FusionRule::RBCM;
  double beta_sum = 0.0, precision = 0.0, prior_precision = 0.0, noise = 0.0;
  double u_precision = 0.0, u_noise = 0.0;  // uniform weights (gPoE fallback), unnormalised
  Eigen::Matrix<double, R, 1> weighted = Eigen::Matrix<double, R, 1>::Zero();
  Eigen::Matrix<double, R, 1> u_weighted = Eigen::Matrix<double, R, 1>::Zero();
  for (int i = 0; i < count; ++i) {
    const ExpertOpinion<R>& o = ops[i];
    const double b =
        o.weight * (entropy_weights
                        ? std::fmax(0.5 * std::log(o.prior_variance / o.latent_variance), 0.0)
                        : 1.0);
    const double p = 1.0 / o.latent_variance;
    const double inv_prior = 1.0 / o.prior_variance;
    const double q = bcm ? p - inv_prior : p;  // this expert's precision contribution
    beta_sum += b;
    prior_precision += inv_prior;
    precision += b * q;
    weighted += (b * p) * o.mean;
    noise += b * o.noise_variance;
    u_precision += q;
    u_weighted += p * o.mean;
    u_noise += o.noise_variance;
  }
  if (rule == FusionRule::GPoE) {
    if (beta_sum > 1e-300) {
      // Normalised weights beta_i / sum beta (they sum to 1).
      const double inv = 1.0 / beta_sum;
      precision *= inv;
      weighted *= inv;
      noise *= inv;
    } else {
      // Far from every expert all betas vanish: gPoE then weights the experts equally.
      const double inv = 1.0 / count;
      precision = u_precision * inv;
      weighted = u_weighted * inv;
      noise = u_noise * inv;
    }
    beta_sum = 1.0;
  }
  if (bcm) precision += prior_precision / count;
  out.latent_variance = 1.0 / precision;
  out.mean = out.latent_variance * weighted;
  out.noise_variance = beta_sum > 0.0 ? noise / beta_sum : ops[0].noise_variance;
  return out;
}

}  // namespace ogpoe
