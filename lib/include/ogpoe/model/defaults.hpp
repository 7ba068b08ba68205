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

/// Samples between two rebuilds of the global expert (OgpoeConfig::global_rebuild_samples): a
/// quarter of the warm-up, at least 1 (docs/results/robots.md, "The global expert").
constexpr std::int64_t default_global_rebuild(int dims) noexcept {
  return default_warm_up(dims) / 4 > 0 ? default_warm_up(dims) / 4 : 1;
}

/// The global expert's inducing capacity G for D input dimensions and a reservoir of `rows` rows
/// (OgpoeModel::kGlobalInducing): 32 per input dimension, at most 256 and at most the rows it is
/// selected from. Memory and predict cost grow as G^2 (docs/model.md, "The global expert").
constexpr int default_global_inducing(int dims, int rows) noexcept {
  const int g = 32 * dims < 256 ? 32 * dims : 256;
  return g < rows ? g : rows;
}

}  // namespace ogpoe
