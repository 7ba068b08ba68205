// The L-BFGS-B sizes the tests use, compiled once in ogpoe_test_lbfgsb_sizes (lbfgsb_sizes_*.cpp)
// and declared extern here: each test file links them instead of compiling the solver again
// (minimize() takes the objective as a function pointer, so one instantiation per size serves
// every test objective). 1073 = 21 * 50 + 23 is the SARCOS trainer's, compiled in ogpoe::shapes.
#pragma once

#include "ogpoe/lbfgsb.hpp"
#include "ogpoe/shapes/21x50x1x200.hpp"

// X(N, Memory), split in three lists: one translation unit each.
#define OGPOE_TEST_LBFGSB_SIZES_A(X) X(1, 10) X(2, 10) X(3, 10) X(4, 10) X(5, 10) X(6, 10)
#define OGPOE_TEST_LBFGSB_SIZES_B(X) X(10, 10) X(10, 1) X(10, 3) X(10, 30) X(20, 10)
#define OGPOE_TEST_LBFGSB_SIZES_C(X) X(25, 10) X(40, 5) X(50, 10) X(100, 10) X(1000, 10)

#ifndef OGPOE_TEST_LBFGSB_PREFIX
#define OGPOE_TEST_LBFGSB_PREFIX extern
#endif
#define OGPOE_TEST_LBFGSB_TEMPLATE(N, Memory) \
  OGPOE_TEST_LBFGSB_PREFIX template class ::ogpoe::Lbfgsb<N, Memory>;
OGPOE_TEST_LBFGSB_SIZES_A(OGPOE_TEST_LBFGSB_TEMPLATE)
OGPOE_TEST_LBFGSB_SIZES_B(OGPOE_TEST_LBFGSB_TEMPLATE)
OGPOE_TEST_LBFGSB_SIZES_C(OGPOE_TEST_LBFGSB_TEMPLATE)
#undef OGPOE_TEST_LBFGSB_TEMPLATE
