// The class templates that make up one model shape, for explicit instantiation: lib/src compiles
// each shipped shape once (ogpoe::shapes), and ogpoe/shapes/<shape>.hpp declares it `extern` so
// that a translation unit using it links that code instead of instantiating the sparse GP,
// L-BFGS-B and model templates again, the bulk of every build (docs/CONTRIBUTING.md, "Build
// time"). Any other shape keeps working header-only.
#pragma once

#include "ogpoe/lbfgsb.hpp"
#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/sparse_gp/expert_trainer.hpp"
#include "ogpoe/sparse_gp/online_bound.hpp"

// The precompiled code's layout depends on Eigen's static alignment (EIGEN_MAX_STATIC_ALIGN_BYTES:
// 32 with AVX, 16 without): a translation unit compiled with another -march than ogpoe::shapes
// would link members that use other offsets than its own code. Every translation unit that
// includes a shape header references a symbol named after its own alignment, and only the
// library's alignment is defined (lib/src/shapes_abi.cpp): a mismatch fails to link, naming it.
#define OGPOE_SHAPES_ABI_TAG_(bytes) ogpoe_shapes_built_with_eigen_align_##bytes
#define OGPOE_SHAPES_ABI_TAG(bytes) OGPOE_SHAPES_ABI_TAG_(bytes)
namespace ogpoe::detail {
extern const int OGPOE_SHAPES_ABI_TAG(EIGEN_MAX_STATIC_ALIGN_BYTES);
[[gnu::used]] static const int* const kShapesAbiGuard =
    &OGPOE_SHAPES_ABI_TAG(EIGEN_MAX_STATIC_ALIGN_BYTES);
}  // namespace ogpoe::detail

// One trainer shape: the online bound, the expert trainer and the L-BFGS-B of its D M + D + 2
// variables. prefix `extern` declares, an empty prefix defines.
#define OGPOE_TRAINER_TEMPLATES(prefix, D, M, R, N)         \
  prefix template class ::ogpoe::OnlineBound<D, M, R, N>;   \
  prefix template class ::ogpoe::ExpertTrainer<D, M, R, N>; \
  prefix template class ::ogpoe::Lbfgsb<(D) * (M) + (D) + 2>;
#define OGPOE_MODEL_TEMPLATE(prefix, D, M, R, K, N) \
  prefix template class ::ogpoe::OgpoeModel<D, M, R, K, N>;
