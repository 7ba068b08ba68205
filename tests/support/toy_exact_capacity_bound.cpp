// Compiles the online bound of the toy's exact-capacity shape (toy_exact_capacity.hpp).
#include "toy_exact_capacity.hpp"

template class ::ogpoe::OnlineBound<1, 10, 1, 20>;
