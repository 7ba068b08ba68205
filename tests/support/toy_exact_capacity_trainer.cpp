// Compiles the expert trainer of the toy's exact-capacity shape (toy_exact_capacity.hpp); its
// bound is compiled in toy_exact_capacity_bound.cpp.
#include "toy_exact_capacity.hpp"

template class ::ogpoe::ExpertTrainer<1, 10, 1, 20>;
