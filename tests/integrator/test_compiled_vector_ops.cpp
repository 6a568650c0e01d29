// The compiled N_Vector kernels against SUNDIALS' own serial kernels: bit-identical results for
// every special case of the coefficients (1, -1, equal, opposite, general) and aliasing of the
// output with an input, on random data.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "integrator/compiled_vector_ops.hpp"
#include "integrator/sundials_compat.hpp"

namespace deltasim {
namespace {

constexpr int kN = 23;

class CompiledVectorOps : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!sundials::compiled_vector_ops_apply()) GTEST_SKIP() << "this SUNDIALS release keeps its own kernels";
    ASSERT_EQ(sundials::create_context(&ctx_), 0);
  }
  void TearDown() override {
    for (N_Vector v : made_) N_VDestroy(v);
    if (ctx_) SUNContext_Free(&ctx_);
  }
  /// A random vector with the library's kernels (fused ops on) and its twin with ours.
  std::pair<N_Vector, N_Vector> twin(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    N_Vector a = N_VNew_Serial(kN, ctx_), b = N_VNew_Serial(kN, ctx_);
    N_VEnableFusedOps_Serial(a, SUNTRUE);
    N_VEnableFusedOps_Serial(b, SUNTRUE);
    sundials::use_compiled_vector_ops(b);
    for (int i = 0; i < kN; ++i) NV_Ith_S(a, i) = NV_Ith_S(b, i) = u(rng);
    made_.push_back(a);
    made_.push_back(b);
    return {a, b};
  }
  static bool same(N_Vector a, N_Vector b) { return std::memcmp(NV_DATA_S(a), NV_DATA_S(b), sizeof(double) * kN) == 0; }
  SUNContext ctx_ = nullptr;
  std::vector<N_Vector> made_;
};

const std::vector<std::pair<double, double>> kCoefficients = {
    {1, 1}, {1, -1}, {-1, 1}, {1, 0.3}, {0.3, 1}, {-1, 0.3}, {0.3, -1}, {0.7, 0.7}, {0.7, -0.7}, {0.7, 1.9}, {0, 2.5}};

TEST_F(CompiledVectorOps, LinearSumIsBitIdenticalInEveryCaseAndAliasing) {
  for (const auto& [a, b] : kCoefficients)
    for (int alias = 0; alias < 3; ++alias) {  // z separate, z = x, z = y
      auto [x1, x2] = twin(1);
      auto [y1, y2] = twin(2);
      auto [z1, z2] = twin(3);
      N_Vector o1 = alias == 1 ? x1 : alias == 2 ? y1 : z1, o2 = alias == 1 ? x2 : alias == 2 ? y2 : z2;
      N_VLinearSum(a, x1, b, y1, o1);
      N_VLinearSum(a, x2, b, y2, o2);
      EXPECT_TRUE(same(o1, o2)) << "a " << a << " b " << b << " alias " << alias;
    }
}

TEST_F(CompiledVectorOps, LinearSumVectorArrayIsBitIdenticalInEveryCaseAndAliasing) {
  for (const auto& [a, b] : kCoefficients)
    for (int nvec = 1; nvec <= 3; ++nvec)
      for (int alias = 0; alias < 3; ++alias) {  // Z separate, Z = X, Z = Y (the arrays themselves)
        std::vector<N_Vector> X1, X2, Y1, Y2, Z1, Z2;
        for (int i = 0; i < nvec; ++i) {
          const unsigned k = 40 + 3 * static_cast<unsigned>(i);
          auto [x1, x2] = twin(k);
          auto [y1, y2] = twin(k + 1);
          auto [z1, z2] = twin(k + 2);
          X1.push_back(x1), X2.push_back(x2), Y1.push_back(y1), Y2.push_back(y2), Z1.push_back(z1), Z2.push_back(z2);
        }
        std::vector<N_Vector>& O1 = alias == 1 ? X1 : alias == 2 ? Y1 : Z1;
        std::vector<N_Vector>& O2 = alias == 1 ? X2 : alias == 2 ? Y2 : Z2;
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, a, X1.data(), b, Y1.data(), O1.data()), 0);
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, a, X2.data(), b, Y2.data(), O2.data()), 0);
        for (int i = 0; i < nvec; ++i)
          EXPECT_TRUE(same(O1[static_cast<std::size_t>(i)], O2[static_cast<std::size_t>(i)]))
              << "a " << a << " b " << b << " nvec " << nvec << " alias " << alias << " i " << i;
      }
}

TEST_F(CompiledVectorOps, ScaleVectorArrayIsBitIdenticalInPlaceAndNot) {
  for (int nvec = 1; nvec <= 4; ++nvec)
    for (bool in_place : {false, true}) {
      std::vector<N_Vector> X1, X2, Z1, Z2;
      std::vector<double> c;
      for (int i = 0; i < nvec; ++i) {
        auto [x1, x2] = twin(60 + 2 * static_cast<unsigned>(i));
        auto [z1, z2] = twin(61 + 2 * static_cast<unsigned>(i));
        X1.push_back(x1), X2.push_back(x2), Z1.push_back(z1), Z2.push_back(z2);
        c.push_back(i == 1 ? 1.0 : i == 2 ? -1.0 : 0.41 * (i + 1));  // the exact products too
      }
      std::vector<N_Vector>& O1 = in_place ? X1 : Z1;
      std::vector<N_Vector>& O2 = in_place ? X2 : Z2;
      ASSERT_EQ(N_VScaleVectorArray(nvec, c.data(), X1.data(), O1.data()), 0);
      ASSERT_EQ(N_VScaleVectorArray(nvec, c.data(), X2.data(), O2.data()), 0);
      for (int i = 0; i < nvec; ++i)
        EXPECT_TRUE(same(O1[static_cast<std::size_t>(i)], O2[static_cast<std::size_t>(i)]))
            << "nvec " << nvec << " in place " << in_place << " i " << i;
    }
}

TEST_F(CompiledVectorOps, ScaleLinearCombinationAndScaleAddMultiAreBitIdentical) {
  for (double c : {1.0, -1.0, 0.37}) {
    auto [x1, x2] = twin(4);
    auto [z1, z2] = twin(5);
    N_VScale(c, x1, z1);
    N_VScale(c, x2, z2);
    EXPECT_TRUE(same(z1, z2)) << c;
    N_VScale(c, x1, x1);
    N_VScale(c, x2, x2);
    EXPECT_TRUE(same(x1, x2)) << c;
  }
  for (int nvec = 1; nvec <= 18; ++nvec)
    for (int mode = 0; mode < 4; ++mode) {  // z separate, z = X[0] with c0 = 1, z = X[0], z = X[last]
      std::vector<N_Vector> X1, X2;
      std::vector<double> c;
      for (int i = 0; i < nvec; ++i) {
        auto [p, q] = twin(10 + static_cast<unsigned>(i));
        X1.push_back(p);
        X2.push_back(q);
        c.push_back(i == 0 && mode == 1 ? 1.0 : 0.3 * (i + 1) - 0.7);
      }
      auto [z1, z2] = twin(9);
      N_Vector o1 = mode == 0 ? z1 : (mode == 3 ? X1.back() : X1[0]),
               o2 = mode == 0 ? z2 : (mode == 3 ? X2.back() : X2[0]);
      ASSERT_EQ(N_VLinearCombination(nvec, c.data(), X1.data(), o1), 0);
      ASSERT_EQ(N_VLinearCombination(nvec, c.data(), X2.data(), o2), 0);
      EXPECT_TRUE(same(o1, o2)) << "nvec " << nvec << " mode " << mode;
      std::vector<N_Vector> Y1 = X1, Y2 = X2, Z1, Z2;
      for (int i = 0; i < nvec; ++i) {
        auto [p, q] = twin(30 + static_cast<unsigned>(i));
        Z1.push_back(p);
        Z2.push_back(q);
      }
      ASSERT_EQ(N_VScaleAddMulti(nvec, c.data(), z1, Y1.data(), mode == 2 ? Y1.data() : Z1.data()), 0);
      ASSERT_EQ(N_VScaleAddMulti(nvec, c.data(), z2, Y2.data(), mode == 2 ? Y2.data() : Z2.data()), 0);
      for (int i = 0; i < nvec; ++i)
        EXPECT_TRUE(mode == 2 ? same(Y1[i], Y2[i]) : same(Z1[i], Z2[i])) << "scale-add nvec " << nvec << " i " << i;
    }
}

TEST_F(CompiledVectorOps, NormsAndElementwiseKernelsAreBitIdentical) {
  auto [x1, x2] = twin(20);
  auto [w1, w2] = twin(21);
  auto [m1, m2] = twin(22);  // a mask: positive entries count
  EXPECT_EQ(N_VWrmsNorm(x1, w1), N_VWrmsNorm(x2, w2));
  EXPECT_EQ(N_VWrmsNormMask(x1, w1, m1), N_VWrmsNormMask(x2, w2, m2));
  EXPECT_EQ(N_VMaxNorm(x1), N_VMaxNorm(x2));
  auto [z1, z2] = twin(23);
  N_VProd(x1, w1, z1);
  N_VProd(x2, w2, z2);
  EXPECT_TRUE(same(z1, z2));
  N_VDiv(x1, w1, z1);
  N_VDiv(x2, w2, z2);
  EXPECT_TRUE(same(z1, z2));
  N_VAbs(x1, z1);
  N_VAbs(x2, z2);
  EXPECT_TRUE(same(z1, z2));
  N_VInv(x1, z1);
  N_VInv(x2, z2);
  EXPECT_TRUE(same(z1, z2));
  N_VAddConst(x1, 0.25, z1);
  N_VAddConst(x2, 0.25, z2);
  EXPECT_TRUE(same(z1, z2));
  N_VConst(1.5, z1);
  N_VConst(1.5, z2);
  EXPECT_TRUE(same(z1, z2));
}

}  // namespace
}  // namespace deltasim
