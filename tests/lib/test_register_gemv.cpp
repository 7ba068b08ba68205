// gemv_registers (the predict path's matrix-vector kernel) against Eigen's product, over shapes
// that cover every remainder of the four-wide accumulators and many random seeds.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

#include "ogpoe/register_gemv.hpp"

namespace {

// y against Eigen's product of the same A (rows x cols, column-major) and x. Dynamic-size: one
// instantiation of the reference serves every shape (the shapes are gemv_registers'). Rounding
// only: each entry is a sum of cols products, bounded by |A||x| row-wise.
void expect_equals_eigens_product(const double* A, const double* x, const double* y, int rows,
                                  int cols, unsigned seed) {
  const Eigen::Map<const Eigen::MatrixXd> a(A, rows, cols);
  const Eigen::Map<const Eigen::VectorXd> v(x, cols);
  const Eigen::VectorXd ref = a * v;
  const Eigen::VectorXd scale = a.cwiseAbs() * v.cwiseAbs();
  for (int r = 0; r < rows; ++r)
    ASSERT_NEAR(y[r], ref(r), 4.0 * cols * 1.2e-16 * scale(r) + 1e-300)
        << rows << "x" << cols << " seed " << seed << " row " << r;
}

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
    ASSERT_NO_FATAL_FAILURE(
        expect_equals_eigens_product(A.data(), x.data(), y.data(), Rows, Cols, s));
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
