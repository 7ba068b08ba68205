// Compiles the test sizes of list C in lbfgsb_sizes.hpp (the other lists stay extern).
#include "lbfgsb_sizes.hpp"

#define OGPOE_TEST_LBFGSB_DEFINE(N, Memory) template class ::ogpoe::Lbfgsb<N, Memory>;
OGPOE_TEST_LBFGSB_SIZES_C(OGPOE_TEST_LBFGSB_DEFINE)
