// Memory bounds (docs/wcet.md, "Memory"): sizeof of every capacity-bound type at the paper's
// shapes against its payload formula in D, M, R, K, N, and the stack frames of the RT-path TU
// (rt_path.cpp, compiled with -fstack-usage) against fixed budgets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ogpoe/dense/level3.hpp"
#include "wcet_shapes.hpp"

namespace {

using namespace ogpoe::wcet;
constexpr std::size_t kDouble = sizeof(double);

// Doubles an expert's state holds: theta (D+2), Z and Z_scaled (2DM), P and Cvar (2M^2), H and
// alpha (2MR), Z_scaled_sq (M), 1/l (D), const_term, last_free_energy.
constexpr std::size_t expert_doubles(int D, int M, int R) {
  return static_cast<std::size_t>((D + 2) + 2 * D * M + 2 * M * M + 2 * M * R + M + D + 2);
}
// A predictor: log sf2, log sn2, sf2, sn2, 1/l (D), Z_scaled (DM), |z|^2 (M), alpha (MR),
// Cvar (M^2).
constexpr std::size_t predictor_doubles(int D, int M, int R) {
  return static_cast<std::size_t>(4 + D + D * M + M + M * R + M * M);
}
// The global expert's predictor (sparse_gp/global_expert.hpp): log sf2, log sn2, sf2, sn2, log l
// and 1/l (2D), Z_scaled (GD), |z|^2 (G), alpha (GR), C packed (G (G + 1) / 2); and its count.
constexpr std::size_t global_doubles(int D, int G, int R) {
  return static_cast<std::size_t>(4 + 2 * D + G * D + G + G * R + G * (G + 1) / 2);
}
template <class Model>
constexpr std::size_t global_bytes() {
  return kDouble * global_doubles(Model::kInputDim, Model::kGlobalInducing, Model::kOutputDim) +
         sizeof(double);  // the count, padded
}
// The bound's workspace: X (DN), Y (NR), Z_a (DM), P_a (M^2), H_a (MR), 18 M x M, 3 M x N,
// 4 M x R, the residual (NR), const_a.
constexpr int max2(int a, int b) {
  return a > b ? a : b;
}
// The bound's matrices, plus the packing buffers of its level-3 kernels (ogpoe/dense/level3.hpp):
// an lhs of max(M, D) x max(M, N, R) and an rhs of max(M, R) x max(M, N), each with the kernels'
// slack.
constexpr std::size_t bound_doubles(int D, int M, int R, int N) {
  return static_cast<std::size_t>(D * N + N * R + D * M + M * M + M * R + 18 * M * M + 3 * M * N +
                                  4 * M * R + N * R + 1) +
         ogpoe::dense::lhs_pack(max2(M, D), max2(max2(M, N), R)) +
         ogpoe::dense::rhs_pack(max2(M, R), max2(M, N));
}

template <class T>
void expect_between(const char* what, std::size_t payload_bytes, std::size_t slack_bytes) {
  std::printf("  sizeof(%s) = %zu bytes (payload %zu)\n", what, sizeof(T), payload_bytes);
  EXPECT_GE(sizeof(T), payload_bytes) << what;
  EXPECT_LE(sizeof(T), payload_bytes + slack_bytes)
      << what << " grew beyond its capacity formula (docs/wcet.md)";
}

TEST(MemoryBounds, CapacityTypesMatchTheirFormulas) {
  constexpr int D = kSarcosD, M = kSarcosM, R = kSarcosR, K = kMaxExperts, N = kBatchCapacity;
  expect_between<SarcosExpert>("SparseGpExpert<21,50,1>", kDouble * expert_doubles(D, M, R), 128);
  expect_between<ogpoe::GpPredictor<D, M, R>>("GpPredictor<21,50,1>",
                                              kDouble * predictor_doubles(D, M, R), 64);
  expect_between<ogpoe::SparseGpExpert<kCtrD, kCtrM, kCtrR>>(
      "SparseGpExpert<6,25,3>", kDouble * expert_doubles(kCtrD, kCtrM, kCtrR), 128);
  expect_between<SarcosBound>("OnlineBound<21,50,1,200>", kDouble * bound_doubles(D, M, R, N), 256);
  // L-BFGS-B (lbfgsb.hpp, lbfgsb/workspace.hpp): S and Y (2 n m), 12 n-vectors, 10 m x m
  // matrices, six 2m-vectors and 7 n-vectors of ints, m = 10; padding of up to 7 doubles per
  // vector (17 of them) and 64 bytes per array (8).
  constexpr std::size_t n = kSarcosVars, m = 10;
  expect_between<SarcosLbfgsb>(
      "Lbfgsb<1073>", kDouble * (2 * n * m + 12 * n + 10 * m * m + 12 * m) + sizeof(int) * 7 * n,
      kDouble * 7 * 17 + 64 * 8);
  // The snapshot: K predictors, the cluster means (DK), the input scaling (2D), the global
  // expert and its gate.
  expect_between<SarcosModel::Snapshot>("Snapshot<21,50,1,K=16>",
                                        K * sizeof(ogpoe::GpPredictor<D, M, R>) +
                                            kDouble * static_cast<std::size_t>(D * K + 2 * D) +
                                            global_bytes<SarcosModel>() + kDouble,
                                        128);
  // The model: K experts + K predictors + one trainer + batch buffers (2 D N + 2 R N) + means,
  // and the reservoir of the shared theta (issue 14): its rows ((D + R) n_r) and their cluster
  // when the experts are retrained from it (n_r ints); its exact fit's workspace is the caller's
  // (OgpoeModel::HyperFit, attach_hyper_fit).
  constexpr int nr = SarcosModel::kReservoir;
  const std::size_t model_payload =
      K * (sizeof(SarcosExpert) + sizeof(ogpoe::GpPredictor<D, M, R>)) + sizeof(SarcosTrainer) +
      kDouble * static_cast<std::size_t>(2 * D * N + 2 * R * N + D * K + D * M + K + (D + R) * nr) +
      sizeof(int) * static_cast<std::size_t>(nr) + global_bytes<SarcosModel>();
  expect_between<SarcosModel>("OgpoeModel<21,50,1,16,200>", model_payload, 4096);
  // The reservoir fit's workspace (the caller's): the exact fit's K_f and L (n_r^2 each), alpha
  // (R n_r), one column of L^-1 and 1/l^2; the job's copy of the reservoir ((D + R) n_r); its own
  // solver of the trainer's size with x and the bounds; three thetas and the bounds (< 1 KiB);
  // the global expert it builds, and the builder's scratch: Z (DG), L_uu, L_B and W (3 G^2),
  // r (GR), v (G), the selection's factor (G n_r), residuals (n_r) and flags (n_r bytes).
  constexpr int G = SarcosModel::kGlobalInducing;
  expect_between<SarcosModel::HyperFit>(
      "ReservoirFit<21,1,400,1073,256>",
      sizeof(SarcosLbfgsb) +
          kDouble * static_cast<std::size_t>(2 * nr * nr + R * nr + nr + D + (D + R) * nr +
                                             3 * kSarcosVars + D * G + 3 * G * G + G * R + G +
                                             G * nr + nr) +
          static_cast<std::size_t>(nr) + global_bytes<SarcosModel>(),
      2048);
  const std::size_t ctr_payload =
      K * (sizeof(ogpoe::SparseGpExpert<kCtrD, kCtrM, kCtrR>) +
           sizeof(ogpoe::GpPredictor<kCtrD, kCtrM, kCtrR>)) +
      sizeof(ogpoe::ExpertTrainer<kCtrD, kCtrM, kCtrR, N>) +
      kDouble * static_cast<std::size_t>(2 * kCtrD * N + 2 * kCtrR * N + kCtrD * K + kCtrD * kCtrM +
                                         K + (kCtrD + kCtrR) * nr) +
      sizeof(int) * static_cast<std::size_t>(nr) + global_bytes<CtrModel>();
  expect_between<CtrModel>("OgpoeModel<6,25,3,16,200>", ctr_payload, 4096);
  // The trainer is the bound, the optimiser and the inducing selection over M + N candidates;
  // absolute caps keep the documented totals honest (docs/wcet.md).
  // Besides them: the inducing selection (factor M (M + N), residual and flags M + N, candidates
  // D (M + N)), x and its box (3 n), Z0 and Z (2 D M), the gradient (n) and the posterior
  // (2 M^2 + 2 M R).
  std::printf("  sizeof(ExpertTrainer<21,50,1,200>) = %zu\n", sizeof(SarcosTrainer));
  const std::size_t trainer_extra =
      kDouble * static_cast<std::size_t>((M + D + 2) * (M + N) + 4 * static_cast<int>(n) +
                                         2 * D * M + 2 * M * M + 2 * M * R);
  EXPECT_LE(sizeof(SarcosTrainer),
            sizeof(SarcosBound) + sizeof(SarcosLbfgsb) + trainer_extra + 4096);
  // 3 MiB until 2026-12-24; the global expert (G = 256: 311 KB) raised it (docs/wcet.md).
  EXPECT_LE(sizeof(SarcosModel), 3.25 * 1024 * 1024) << "SARCOS model over its 3.25 MiB budget";
  EXPECT_LE(sizeof(CtrModel), 1u * 1024 * 1024) << "CTR model over its 1 MiB budget";
}

struct Frame {
  /// Index in OGPOE_WCET_SU_FILE: 0 rt_path, 1 the SARCOS shape, 2 the CTR shape, 3 the level-3
  /// kernels (ogpoe::dense), 4 the L-BFGS-B algorithm (ogpoe::lbfgsb).
  int file = 0;
  std::string function;
  long bytes = -1;
  std::string qualifier;
};

// .su lines: "<file>:<line>:<col>:<function>\t<bytes>\t<static|dynamic|dynamic,bounded>".
// OGPOE_WCET_SU_FILE lists the RT-path TU's file and those of the shipped shapes it calls into
// ('|'-separated). A shape file also holds its models of other capacities K (e.g. the tools'
// K = 512): only the WCET models' (K = kMaxExperts) frames are read.
std::vector<Frame> read_frames() {
  std::vector<Frame> frames;
  const std::string files = OGPOE_WCET_SU_FILE;
  const std::string wcet_k = "int K = " + std::to_string(kMaxExperts) + ";";
  int index = 0;
  for (std::size_t start = 0; start <= files.size(); ++index) {
    const std::size_t end = std::min(files.find('|', start), files.size());
    std::ifstream f(files.substr(start, end - start));
    start = end + 1;
    std::string line;
    while (std::getline(f, line)) {
      const auto t1 = line.find('\t');
      const auto t2 = line.find('\t', t1 + 1);
      if (t1 == std::string::npos || t2 == std::string::npos) continue;
      Frame fr;
      fr.file = index;
      fr.function = line.substr(0, t1);
      if (fr.function.find("int K = ") != std::string::npos &&
          fr.function.find(wcet_k) == std::string::npos)
        continue;
      fr.bytes = std::stol(line.substr(t1 + 1, t2 - t1 - 1));
      fr.qualifier = line.substr(t2 + 1);
      frames.push_back(fr);
    }
  }
  return frames;
}

bool is_dynamic_unbounded(const Frame& fr) {
  return fr.qualifier == "dynamic";
}

TEST(MemoryBounds, RtPathStackFramesAreStaticAndBounded) {
  const auto frames = read_frames();
  ASSERT_FALSE(frames.empty()) << OGPOE_WCET_SU_FILE
                               << " missing or empty: rt_path.cpp must be built with -fstack-usage";
  // The predict path (RT thread): entry point -> fused_predict -> predict_from_cache | fuse, the
  // non-inlined functions besides libm. "dynamic,bounded" is GCC's mark for a realigned frame
  // (aligned Eigen types). The chain's sum is the RT stack bound (docs/wcet.md).
  const struct {
    const char* name;
    long budget;
  } rt[] = {{"wcet::predict_sarcos", 512}, {"wcet::predict_ctr", 512},
            {"ogpoe::fuse(", 512},         {"::fused_predict(", 2048},
            {"predict_from_cache(", 2048}, {"wcet::evaluate_bound_sarcos", 512},
            {"wcet::update_sarcos", 4096}, {"wcet::minimize_sarcos", 4096}};
  for (const auto& e : rt) {
    int found = 0;
    for (const Frame& fr : frames) {
      if (fr.function.find(e.name) == std::string::npos) continue;
      ++found;
      std::printf("  %-28s %7ld bytes %-16s (budget %ld)\n", e.name, fr.bytes, fr.qualifier.c_str(),
                  e.budget);
      EXPECT_LE(fr.bytes, e.budget) << e.name;
      EXPECT_FALSE(is_dynamic_unbounded(fr)) << e.name << " has an unbounded (alloca) frame";
    }
    EXPECT_GT(found, 0) << e.name << " not in " << OGPOE_WCET_SU_FILE;
  }
  // Deepest predict chain: the largest frame of each level (the two shapes are separate chains).
  long chain = 0;
  for (const char* level :
       {"wcet::predict_", "::fused_predict(", "predict_from_cache(", "ogpoe::fuse("}) {
    long worst = 0;
    for (const Frame& fr : frames)
      if (fr.function.find(level) != std::string::npos) worst = std::max(worst, fr.bytes);
    chain += worst;
  }
  std::printf("  predict chain bound: %ld bytes (budget 4096, plus libm exp/log)\n", chain);
  EXPECT_LE(chain, 4096);
  // The training path. No recursion in lib/, so the deepest chain through the TU's non-inlined
  // functions is at most the sum of all their frames. The only unbounded ("dynamic") frames are
  // Eigen's GEMM/TRSM kernels, whose alloca'd blocking buffers Eigen caps by its blocking sizes
  // (docs/wcet.md, "Stack"); anything else dynamic fails.
  long total = 0, largest = 0;
  std::size_t counted = 0;
  for (const Frame& fr : frames) {
    // The SARCOS training path: rt_path.cpp, its shape's library code, the kernels and the
    // optimiser it calls.
    if (fr.file == 0 || fr.file == 1 || fr.file == 3 || fr.file == 4) {
      total += fr.bytes;
      largest = std::max(largest, fr.bytes);
      ++counted;
    }
    if (is_dynamic_unbounded(fr) && fr.function.find("Eigen::internal::") == std::string::npos)
      ADD_FAILURE() << fr.function << ": unbounded stack outside Eigen's product kernels";
  }
  // The frames grow with MaxBatch (the kernel adjoints' M x N temporaries): 1.36 MB at the
  // shipped capacity 200 (2026-12-18); the worker thread has 8 MiB (thread_table.hpp).
  std::printf(
      "  %zu SARCOS training-path frames: largest %ld bytes, sum %ld bytes (budget 2 MiB)\n",
      counted, largest, total);
  EXPECT_LE(total, 2L << 20) << "training-path stack bound over 2 MiB";
}

}  // namespace
