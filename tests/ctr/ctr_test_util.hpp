// Shared helpers for the CTR tests: random configurations within the joint limits.
#pragma once

#include "ogpoe/ctr/design.hpp"
#include "ogpoe/ctr/em_sensor.hpp"

namespace ogpoe::ctr::test {

inline JointVector random_configuration(const RobotDesign& d, const JointLimits& lim, Rng& rng) {
  auto pick = [&](double lo, double hi) { return lo + (hi - lo) * rng.uniform(); };
  const Vec3 a(pick(lim.alpha_min_rad, lim.alpha_max_rad),
               pick(lim.alpha_min_rad, lim.alpha_max_rad),
               pick(lim.alpha_min_rad, lim.alpha_max_rad));
  return JointLimits::from_tip_coordinates(d, pick(lim.tip3_min_m, lim.tip3_max_m),
                                           pick(lim.gap23_min_m, lim.gap23_max_m),
                                           pick(lim.gap12_min_m, lim.gap12_max_m), a);
}

}  // namespace ogpoe::ctr::test
