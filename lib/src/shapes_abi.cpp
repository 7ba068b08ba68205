// The alignment ogpoe::shapes was compiled with (ogpoe/shape_templates.hpp, the link-time guard).
#include <Eigen/Core>

#include "ogpoe/shape_templates.hpp"

namespace ogpoe::detail {
extern const int OGPOE_SHAPES_ABI_TAG(EIGEN_MAX_STATIC_ALIGN_BYTES) = EIGEN_MAX_STATIC_ALIGN_BYTES;
}  // namespace ogpoe::detail
