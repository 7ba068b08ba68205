// Compiles the toy's exact-capacity shape (toy_exact_capacity.hpp): its online bound and expert
// trainer, in one translation unit now that the bound's products are the level-3 kernels of
// ogpoe::dense (docs/CONTRIBUTING.md, "Build time").
#include "toy_exact_capacity.hpp"

template class ::ogpoe::OnlineBound<1, 10, 1, 20>;
template class ::ogpoe::ExpertTrainer<1, 10, 1, 20>;
