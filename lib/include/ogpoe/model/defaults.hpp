// Rules of the default configuration that tools need without the model's templates (a command
// line parser knows D only at run time).
#pragma once

#include <cstdint>

namespace ogpoe {

/// The default's warm-up for D input dimensions: 50 samples per dimension, at most 1,000 (the
/// sample count of the first reservoir fit, OgpoeConfig::shared_hyper_after_samples).
constexpr std::int64_t default_warm_up(int dims) noexcept {
  return 50 * static_cast<std::int64_t>(dims) < 1000 ? 50 * static_cast<std::int64_t>(dims) : 1000;
}

}  // namespace ogpoe
