// The one trainer shape of the tests that lib/ does not ship: the toy's 1 x 10 x 1 with batch
// capacity 20, the exact-capacity twin of the shipped 1x10x1x200 (test_expert_trainer.cpp: a
// batch of n samples inside capacity 200 equals a trainer whose capacity is exactly n). It is
// compiled once in ogpoe_test_shapes (toy_exact_capacity.cpp) and declared extern here.
#pragma once

#include "ogpoe/shapes/1x10x1x200.hpp"  // Lbfgsb<13>: the same solver as the shipped shape's
#include "ogpoe/sparse_gp/expert_trainer.hpp"
#include "ogpoe/sparse_gp/online_bound.hpp"

extern template class ::ogpoe::OnlineBound<1, 10, 1, 20>;
extern template class ::ogpoe::ExpertTrainer<1, 10, 1, 20>;
