// The level-3 kernels (ogpoe/dense/level3.hpp) against plain loops in long double, over random
// extents (every remainder of Eigen's register blocks, up to the shipped shapes' 200), strides
// wider than the rows, both operations, and many seeds; and their refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "ogpoe/dense/level3.hpp"

namespace {

using ogpoe::dense::ConstMatrixView;
using ogpoe::dense::MatrixView;
using ogpoe::dense::Op;
using ogpoe::dense::PackBuffers;

constexpr std::size_t kPack = 256 * 256 + ogpoe::dense::kPackSlack;

/// Aligned packing buffers as large as any test needs.
struct Pack {
  alignas(ogpoe::dense::kPackAlignment) double lhs[kPack];
  alignas(ogpoe::dense::kPackAlignment) double rhs[kPack];
  PackBuffers buffers() { return {lhs, kPack, rhs, kPack}; }
};
Pack& pack() {
  static Pack p;
  return p;
}

/// A column-major matrix with a stride of rows + pad; the padding holds a sentinel that no
/// kernel may overwrite.
struct Mat {
  int rows, cols, stride;
  std::vector<double> v;
  Mat(int r, int c, int pad)
      : rows(r), cols(c), stride(r + pad), v(std::size_t(stride) * c, kPadValue) {}
  static constexpr double kPadValue = 12345.0;
  double& operator()(int i, int j) { return v[std::size_t(i) + std::size_t(j) * stride]; }
  double at(int i, int j) const { return v[std::size_t(i) + std::size_t(j) * stride]; }
  MatrixView view() { return {v.data(), rows, cols, stride}; }
  ConstMatrixView cview() const { return {v.data(), rows, cols, stride}; }
  void fill(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) (*this)(i, j) = n(rng);
  }
  bool padding_intact() const {
    for (int j = 0; j < cols; ++j)
      for (int i = rows; i < stride; ++i)
        if (at(i, j) != kPadValue) return false;
    return true;
  }
};

double op_at(const Mat& a, Op op, int i, int j) {
  return op == Op::Plain ? a.at(i, j) : a.at(j, i);
}

/// |got - want| within the rounding of a sum of `terms` products of magnitude `scale`.
void expect_close(const Mat& got, const std::vector<long double>& want,
                  const std::vector<long double>& scale, int terms, const char* what,
                  unsigned seed) {
  for (int j = 0; j < got.cols; ++j)
    for (int i = 0; i < got.rows; ++i) {
      const std::size_t k = std::size_t(i) + std::size_t(j) * got.rows;
      const double tol = 4.0 * (terms + 2) * 1.2e-16 * static_cast<double>(scale[k]) + 1e-300;
      ASSERT_NEAR(got.at(i, j), static_cast<double>(want[k]), tol)
          << what << " " << got.rows << "x" << got.cols << " seed " << seed << " at " << i << ","
          << j;
    }
  ASSERT_TRUE(got.padding_intact()) << what << " wrote into the stride padding";
}

int extent(std::mt19937& rng) {
  // Mostly small (every remainder of 4- to 12-wide register blocks), sometimes up to 200.
  std::uniform_int_distribution<int> small(1, 40), large(41, 200), pick(0, 4);
  return pick(rng) == 0 ? large(rng) : small(rng);
}

/// One gemm call on random operands of m x k and k x n (as op_a, op_b store them) against the
/// loops; beta 0 puts a NaN into C, which must not be read.
void check_gemm(int m, int n, int k, Op oa, Op ob, double alpha, double beta, std::mt19937& rng,
                unsigned seed, const char* what) {
  std::uniform_int_distribution<int> pad(0, 5);
  Mat A(oa == Op::Plain ? m : k, oa == Op::Plain ? k : m, pad(rng));
  Mat B(ob == Op::Plain ? k : n, ob == Op::Plain ? n : k, pad(rng));
  Mat C(m, n, pad(rng));
  A.fill(rng);
  B.fill(rng);
  C.fill(rng);
  if (beta == 0.0) C(0, 0) = std::nan("");
  std::vector<long double> want(std::size_t(m) * n), scale(want.size());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) {
      long double s = 0.0L, a = 0.0L;
      for (int p = 0; p < k; ++p) {
        const long double t = static_cast<long double>(op_at(A, oa, i, p)) * op_at(B, ob, p, j);
        s += t;
        a += std::fabs(t);
      }
      const std::size_t q = std::size_t(i) + std::size_t(j) * m;
      want[q] = alpha * s + (beta == 1.0 ? C.at(i, j) : 0.0L);
      scale[q] = std::fabs(alpha) * a + (beta == 1.0 ? std::fabs(C.at(i, j)) : 0.0L);
    }
  ASSERT_TRUE(
      ogpoe::dense::gemm(alpha, A.cview(), oa, B.cview(), ob, beta, C.view(), pack().buffers()));
  ASSERT_NO_FATAL_FAILURE(expect_close(C, want, scale, k, what, seed));
}

TEST(DenseLevel3, GemmEqualsLoopsForEveryOperationAndRandomShapes) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> coin(0, 1);
  std::uniform_real_distribution<double> scale(-2.0, 2.0);
  for (unsigned seed = 0; seed < 300; ++seed) {
    const int m = extent(rng), n = extent(rng), k = extent(rng);
    const Op oa = coin(rng) ? Op::Transposed : Op::Plain;
    const Op ob = coin(rng) ? Op::Transposed : Op::Plain;
    const double beta = coin(rng) ? 1.0 : 0.0;
    ASSERT_NO_FATAL_FAILURE(check_gemm(m, n, k, oa, ob, scale(rng), beta, rng, seed, "gemm"));
  }
}

// The vector paths (one output row or column, depth one) for every operation and stride.
TEST(DenseLevel3, GemmVectorAndOuterProductPaths) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> len(1, 60), coin(0, 1);
  unsigned seed = 0;
  for (int which = 0; which < 3; ++which)
    for (int ops = 0; ops < 4; ++ops)
      for (int rep = 0; rep < 10; ++rep, ++seed) {
        int m = len(rng), n = len(rng), k = len(rng);
        (which == 0 ? m : which == 1 ? n : k) = 1;
        const Op oa = ops & 1 ? Op::Transposed : Op::Plain;
        const Op ob = ops & 2 ? Op::Transposed : Op::Plain;
        const double beta = coin(rng) ? 1.0 : 0.0;
        ASSERT_NO_FATAL_FAILURE(
            check_gemm(m, n, k, oa, ob, -1.5, beta, rng, seed, "gemm vector path"));
      }
}

// L lower triangular with a well-conditioned diagonal; its strict upper part holds NaN, which
// no kernel may read.
Mat lower_triangular(int n, std::mt19937& rng) {
  Mat L(n, n, 3);
  L.fill(rng);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) L(i, j) = std::nan("");
    L(j, j) = 2.0 + std::fabs(L(j, j));
  }
  return L;
}
double lower_at(const Mat& L, int i, int j) {
  return i >= j ? L.at(i, j) : 0.0;
}

TEST(DenseLevel3, TriangularProductsEqualLoopsAndNeverReadTheUpperPart) {
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> pad(0, 5), coin(0, 1);
  for (unsigned seed = 0; seed < 200; ++seed) {
    const int n = extent(rng), c = extent(rng);
    const double alpha = std::uniform_real_distribution<double>(-2.0, 2.0)(rng);
    const Mat L = lower_triangular(n, rng);
    const bool left = coin(rng) != 0;
    const Op op = left && coin(rng) ? Op::Transposed : Op::Plain;
    Mat B(left ? n : c, left ? c : n, pad(rng));
    B.fill(rng);
    Mat C(B.rows, B.cols, pad(rng));
    C.fill(rng);
    C(0, 0) = std::nan("");  // overwritten, never read
    std::vector<long double> want(std::size_t(C.rows) * C.cols), scale(want.size());
    for (int j = 0; j < C.cols; ++j)
      for (int i = 0; i < C.rows; ++i) {
        long double s = 0.0L, a = 0.0L;
        for (int p = 0; p < n; ++p) {
          const double l =
              left ? (op == Op::Plain ? lower_at(L, i, p) : lower_at(L, p, i)) : lower_at(L, p, j);
          const long double t = static_cast<long double>(l) * (left ? B.at(p, j) : B.at(i, p));
          s += t;
          a += std::fabs(t);
        }
        const std::size_t q = std::size_t(i) + std::size_t(j) * C.rows;
        want[q] = alpha * s;
        scale[q] = std::fabs(alpha) * a;
      }
    const bool ok = left ? ogpoe::dense::trmm_left_lower(alpha, L.cview(), op, B.cview(), C.view(),
                                                         pack().buffers())
                         : ogpoe::dense::trmm_right_lower(alpha, B.cview(), L.cview(), C.view(),
                                                          pack().buffers());
    ASSERT_TRUE(ok);
    ASSERT_NO_FATAL_FAILURE(
        expect_close(C, want, scale, n, left ? "trmm left" : "trmm right", seed));
  }
}

TEST(DenseLevel3, TriangularSolveIsBackwardStable) {
  // Random triangular matrices are ill-conditioned, so the check is the residual: L X - B within
  // the rounding of |L| |X| (a backward-stable solve), not X against a reference.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pad(0, 5);
  for (unsigned seed = 0; seed < 150; ++seed) {
    const int n = extent(rng), c = extent(rng);
    const Mat L = lower_triangular(n, rng);
    Mat B(n, c, pad(rng));
    B.fill(rng);
    Mat X = B;
    ASSERT_TRUE(ogpoe::dense::trsm_left_lower(L.cview(), X.view(), pack().buffers()));
    ASSERT_TRUE(X.padding_intact());
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < n; ++i) {
        long double r = -static_cast<long double>(B.at(i, j)), a = std::fabs(B.at(i, j));
        for (int p = 0; p <= i; ++p) {
          const long double t = static_cast<long double>(L.at(i, p)) * X.at(p, j);
          r += t;
          a += std::fabs(t);
        }
        ASSERT_LE(std::fabs(static_cast<double>(r)),
                  4.0 * (n + 2) * 1.2e-16 * static_cast<double>(a))
            << n << "x" << c << " seed " << seed << " at " << i << "," << j;
      }
  }
}

TEST(DenseLevel3, SymmetricRankUpdateTouchesOnlyTheLowerTriangle) {
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> pad(0, 5);
  for (unsigned seed = 0; seed < 150; ++seed) {
    const int n = extent(rng), k = extent(rng);
    const double alpha = std::uniform_real_distribution<double>(-2.0, 2.0)(rng);
    Mat A(n, k, pad(rng));
    A.fill(rng);
    Mat C(n, n, pad(rng));
    C.fill(rng);
    const Mat before = C;
    std::vector<long double> want(std::size_t(n) * n), scale(want.size());
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        long double s = 0.0L, a = 0.0L;
        for (int p = 0; p < k; ++p) {
          const long double t = static_cast<long double>(A.at(i, p)) * A.at(j, p);
          s += t;
          a += std::fabs(t);
        }
        const std::size_t q = std::size_t(i) + std::size_t(j) * n;
        want[q] = i >= j ? alpha * s + C.at(i, j) : C.at(i, j);
        scale[q] = i >= j ? std::fabs(alpha) * a + std::fabs(C.at(i, j)) : 0.0L;
      }
    ASSERT_TRUE(ogpoe::dense::syrk_lower(alpha, A.cview(), C.view(), pack().buffers()));
    ASSERT_NO_FATAL_FAILURE(expect_close(C, want, scale, k, "syrk", seed));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < j; ++i) ASSERT_EQ(C.at(i, j), before.at(i, j)) << "upper part changed";
  }
}

TEST(DenseLevel3, RefusesMismatchedShapesAndBuffersAndLeavesTheOutputAlone) {
  std::mt19937 rng(5);
  Mat A(8, 5, 0), B(5, 6, 0), C(8, 6, 1), L(8, 8, 0), W(5, 5, 0);
  A.fill(rng);
  B.fill(rng);
  C.fill(rng);
  L.fill(rng);
  const std::vector<double> c0 = C.v;
  PackBuffers ok = pack().buffers();
  // Shapes.
  EXPECT_FALSE(
      ogpoe::dense::gemm(1.0, A.cview(), Op::Transposed, B.cview(), Op::Plain, 0.0, C.view(), ok));
  EXPECT_FALSE(ogpoe::dense::gemm(1.0, A.cview(), Op::Plain, B.cview(), Op::Plain, 0.5, C.view(),
                                  ok));  // beta other than 0 or 1
  EXPECT_FALSE(ogpoe::dense::trmm_left_lower(1.0, A.cview(), Op::Plain, B.cview(), C.view(), ok));
  EXPECT_FALSE(ogpoe::dense::trmm_right_lower(1.0, C.cview(), W.cview(), C.view(), ok));
  EXPECT_FALSE(ogpoe::dense::trsm_left_lower(W.cview(), C.view(), ok));
  EXPECT_FALSE(ogpoe::dense::syrk_lower(1.0, A.cview(), C.view(), ok));
  MatrixView bad_stride = C.view();
  bad_stride.stride = 7;
  EXPECT_FALSE(
      ogpoe::dense::gemm(1.0, A.cview(), Op::Plain, B.cview(), Op::Plain, 0.0, bad_stride, ok));
  MatrixView empty = C.view();
  empty.cols = 0;
  EXPECT_FALSE(ogpoe::dense::trmm_left_lower(1.0, L.cview(), Op::Plain, B.cview(), empty, ok));
  // Buffers: too small (8 x 5 lhs needs 40 doubles plus slack), misaligned, missing.
  PackBuffers small = ok;
  small.lhs_size = ogpoe::dense::lhs_pack(8, 5) - 1;
  EXPECT_FALSE(
      ogpoe::dense::gemm(1.0, A.cview(), Op::Plain, B.cview(), Op::Plain, 0.0, C.view(), small));
  PackBuffers shifted = ok;
  shifted.rhs += 1;
  shifted.rhs_size -= 1;
  EXPECT_FALSE(
      ogpoe::dense::gemm(1.0, A.cview(), Op::Plain, B.cview(), Op::Plain, 0.0, C.view(), shifted));
  PackBuffers none = ok;
  none.lhs = nullptr;
  EXPECT_FALSE(ogpoe::dense::syrk_lower(1.0, A.cview(), L.view(), none));
  EXPECT_EQ(C.v, c0) << "a refused call changed its output";
  // The exact sizes are enough.
  PackBuffers exact{ok.lhs, ogpoe::dense::lhs_pack(8, 5), ok.rhs, ogpoe::dense::rhs_pack(5, 6)};
  EXPECT_TRUE(
      ogpoe::dense::gemm(1.0, A.cview(), Op::Plain, B.cview(), Op::Plain, 0.0, C.view(), exact));
}

TEST(DenseLevel3, NoHeapAtTheLargestShippedExtents) {
  OGPOE_REQUIRE_ALLOC_COUNTING();
  std::mt19937 rng(6);
  Mat A(50, 200, 0), B(200, 50, 0), C(50, 50, 0), E(50, 50, 0), D(50, 200, 0);
  const Mat L = lower_triangular(50, rng);
  A.fill(rng);
  B.fill(rng);
  std::uint64_t calls = 0;
  {
    ogpoe::test::AllocationScope scope;
    const PackBuffers p = pack().buffers();
    EXPECT_TRUE(
        ogpoe::dense::gemm(1.0, A.cview(), Op::Plain, B.cview(), Op::Plain, 0.0, C.view(), p));
    EXPECT_TRUE(ogpoe::dense::gemm(1.0, B.cview(), Op::Transposed, A.cview(), Op::Transposed, 1.0,
                                   C.view(), p));
    EXPECT_TRUE(
        ogpoe::dense::trmm_left_lower(1.0, L.cview(), Op::Transposed, A.cview(), D.view(), p));
    EXPECT_TRUE(ogpoe::dense::trmm_right_lower(1.0, C.cview(), L.cview(), E.view(), p));
    EXPECT_TRUE(ogpoe::dense::trsm_left_lower(L.cview(), D.view(), p));
    EXPECT_TRUE(ogpoe::dense::syrk_lower(1.0, A.cview(), C.view(), p));
    calls = scope.count();
  }
  EXPECT_EQ(calls, 0u);
}

}  // namespace
