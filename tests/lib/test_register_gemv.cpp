// gemv_registers (the predict path's matrix-vector kernel) against Eigen's product, over shapes
// that cover every remainder of the four-wide accumulators and many random seeds.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

#include "ogpoe/register_gemv.hpp"

namespace {

template <int Rows, int Cols>
void check_shape(unsigned seeds) {
  std::mt19937 rng(Rows * 131u + Cols);
  std::normal_distribution<double> n(0.0, 1.0);
  for (unsigned s = 0; s < seeds; ++s) {
    Eigen::Matrix<double, Rows, Cols> A;
    Eigen::Matrix<double, Cols, 1> x;
    for (Eigen::Index i = 0; i < A.size(); ++i) A(i) = n(rng);
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = n(rng);
    Eigen::Matrix<double, Rows, 1> y;
    y.setConstant(1e300);  // every entry must be written
    ogpoe::gemv_registers<Rows, Cols>(A.data(), x.data(), y.data());
    const Eigen::Matrix<double, Rows, 1> ref = A * x;
    // Rounding only: each entry is a sum of Cols products, bounded by |A||x| row-wise.
    const Eigen::Matrix<double, Rows, 1> scale = A.cwiseAbs() * x.cwiseAbs();
    for (int r = 0; r < Rows; ++r)
      ASSERT_NEAR(y(r), ref(r), 4.0 * Cols * 1.2e-16 * scale(r) + 1e-300)
          << Rows << "x" << Cols << " seed " << s << " row " << r;
  }
}

TEST(RegisterGemv, EqualsEigensProductForEveryRemainderAndManySeeds) {
  check_shape<1, 1>(50);
  check_shape<2, 3>(50);
  check_shape<3, 5>(50);
  check_shape<4, 4>(50);
  check_shape<5, 2>(50);
  check_shape<7, 9>(50);
  check_shape<13, 7>(50);
  check_shape<25, 6>(50);   // CTR: M = 25, D = 6
  check_shape<25, 25>(50);  // CTR: Cvar
  check_shape<50, 21>(50);  // SARCOS: M = 50, D = 21
  check_shape<50, 50>(50);  // SARCOS: Cvar
  check_shape<61, 2>(50);
}

// The result does not depend on what y held, and a zero x gives exactly zero.
TEST(RegisterGemv, ZeroInputGivesExactZero) {
  Eigen::Matrix<double, 50, 21> A = Eigen::Matrix<double, 50, 21>::Random();
  Eigen::Matrix<double, 21, 1> x = Eigen::Matrix<double, 21, 1>::Zero();
  Eigen::Matrix<double, 50, 1> y = Eigen::Matrix<double, 50, 1>::Constant(7.0);
  ogpoe::gemv_registers<50, 21>(A.data(), x.data(), y.data());
  EXPECT_EQ(y.cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
