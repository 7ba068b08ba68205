// ogpoe-sarcos: the SARCOS inverse-dynamics benchmark of issue 6 in one process: the paper's
// protocol (OGPoE paper Section IV-B: whole-training-set standardisation, batches of 100 in file
// order, M = 50, lambda = 3.5), the Fig. 4 baselines computed on the same data in the same run,
// the Fig. 3 sweeps, all 7 joints, prequential error and cost. Human table on stdout, one JSON
// object per result on --json (read by sim/sarcos/plot_sarcos.py). docs/results/sarcos.md.
#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "exact_gp.hpp"
#include "sarcos_data.hpp"
#include "shapes.hpp"

namespace {

using namespace sarcos;

struct Args {
  std::string data_dir, json, sets = "real,gpml", variants = "paper,single,lambda3.0";
  int rows = 0;
  int M = 50;
  bool sweep = false, joints7 = true;
  std::vector<int> exact{2000, 4000};
  int exact_evals = 40;    ///< L-BFGS-B evaluations of the NLML on the fit subset
  int exact_fit_n = 1000;  ///< the hyperparameters are fitted on this many of the subset's points
  int exact_refine = 4;    ///< then refined with this many evaluations on subsets <= 2000
  unsigned seed = 1;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string t;
  while (std::getline(ss, t, ','))
    if (!t.empty()) out.push_back(t);
  return out;
}

const char* kUsage =
    "ogpoe-sarcos [--data-dir DIR] [--sets real,gpml] [--rows N] [--variants LIST] [--sweep]\n"
    "             [--no-joints7] [--exact N1,N2|none] [--exact-evals E] [--exact-fit-n N]\n"
    "             [--exact-refine E] [--seed S] [--json OUT]\n"
    "  DIR (or OGPOE_DATA_DIR) holds sarcos_real/ and sarcos/ (see docs/results/sarcos.md).\n"
    "  variants: paper (M=50, lambda=3.5, radius rule, l <= 2 lambda), single (lambda=inf, K=1),\n"
    "            coarse (lambda 5, no l cap), noellcap, prior, sqrule,\n"
    "            lambdaX.Y (the paper's variant with lambda X.Y)\n";

bool parse(int argc, char** argv, Args& a) {
  if (const char* e = std::getenv("OGPOE_DATA_DIR")) a.data_dir = e;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto val = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (k == "--data-dir")
      a.data_dir = val();
    else if (k == "--json")
      a.json = val();
    else if (k == "--sets")
      a.sets = val();
    else if (k == "--variants")
      a.variants = val();
    else if (k == "--rows")
      a.rows = std::atoi(val().c_str());
    else if (k == "--sweep")
      a.sweep = true;
    else if (k == "--no-joints7")
      a.joints7 = false;
    else if (k == "--exact-evals")
      a.exact_evals = std::atoi(val().c_str());
    else if (k == "--seed")
      a.seed = static_cast<unsigned>(std::atoi(val().c_str()));
    else if (k == "--exact") {
      a.exact.clear();
      const std::string v = val();
      if (v != "none")
        for (const auto& t : split(v)) a.exact.push_back(std::atoi(t.c_str()));
    } else {
      std::fprintf(stderr, "%s", kUsage);
      return false;
    }
  }
  if (a.data_dir.empty()) {
    std::fprintf(stderr,
                 "ogpoe-sarcos: no data directory: pass --data-dir DIR or set OGPOE_DATA_DIR "
                 "(DIR/sarcos_real/sarcos_real_{train,test}.csv.gz: the IAS real-SARCOS set; "
                 "DIR/sarcos/sarcos_inv{_train,_test}.csv.gz: GPML, see "
                 "sim/sarcos/mat_to_csv.py)\n");
    return false;
  }
  return true;
}

std::string jarr(const std::vector<double>& v) {
  std::string s = "[";
  char b[40];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(b, sizeof b, "%s%.8g", i ? "," : "", v[i]);
    s += b;
  }
  return s + "]";
}
std::string jsum(const Summary3& s) {
  char b[128];
  std::snprintf(b, sizeof b, "{\"median\":%.6g,\"p99\":%.6g,\"max\":%.6g}", s.median, s.p99, s.max);
  return b;
}
std::string jscores(const Scores& s) {
  return "{\"rmse_all\":" + jarr(s.rmse_all) + ",\"nmse_all\":" + jarr(s.nmse_all) +
         ",\"rmse_held\":" + jarr(s.rmse_held) + ",\"nmse_held\":" + jarr(s.nmse_held) + "}";
}

struct Out {
  std::ofstream json;
  void line(const std::string& s) {
    if (json) json << s << "\n" << std::flush;
  }
};

void print_row(const std::string& set, const std::string& name, const Scores& s,
               const char* extra) {
  std::printf("%-12s %-28s nMSE %.5f (held-out %.5f)  RMSE %.4f (held-out %.4f)  %s\n", set.c_str(),
              name.c_str(), s.nmse_all[0], s.nmse_held[0], s.rmse_all[0], s.rmse_held[0], extra);
  std::fflush(stdout);
}

// Named variants. "paper" is the paper's protocol; the others change one or two things each
// (docs/results/sarcos.md has what each measured).
bool variant(const std::string& v, StreamOptions& o, int& M) {
  o = StreamOptions{};
  o.name = v;
  M = 50;
  if (v == "paper") return true;
  if (v == "single") {  // lambda = infinity: one streaming expert sees every sample
    o.lambda = 1e9;
    o.kmax = 1;
    o.initial_lengthscale = 3.5;  // the paper's experts start at l = lambda = 3.5
    o.all_fusions = false;
    return true;
  }
  if (v == "noellcap") {
    o.ell_bound_from_lambda = false;
    return true;
  }
  if (v == "prior") {
    o.log_prior_std = 1.0;
    return true;
  }
  if (v == "sqrule") {
    o.rule = ogpoe::DpMeansRule::SquaredDistance;
    return true;
  }
  if (v == "coarse") {  // measured worse: K 27, nMSE 0.134 (docs/results/sarcos.md)
    o.ell_bound_from_lambda = false;
    o.lambda = 5.0;
    return true;
  }
  if (v.rfind("lambda", 0) == 0) {
    o.lambda = std::atof(v.c_str() + 6);
    return o.lambda > 0;
  }
  return false;
}

void report_stream(Out& out, const std::string& set, const StreamResult& r, const char* kind) {
  char extra[256];
  std::snprintf(extra, sizeof extra,
                "K %d  train %.1f s  update ms %.1f/%.1f/%.1f  predict us %.1f  preq nMSE %.4f",
                r.K, r.train_seconds, r.update_ms.median, r.update_ms.p99, r.update_ms.max,
                r.predict_us.median, r.preq_nmse.empty() ? 0.0 : r.preq_nmse[0]);
  std::string joints;
  for (int j : r.opt.joints) joints += (joints.empty() ? "" : ",") + std::to_string(j + 1);
  for (const auto& [fusion, s] : r.fusion_scores) {
    const std::string name = r.opt.name + " M" + std::to_string(r.M) + " " + fusion;
    if (r.opt.joints.size() == 1) print_row(set, name, s, extra);
  }
  if (r.opt.joints.size() > 1) {
    const Scores& s = r.fusion_scores[0].second;
    std::printf("%-12s %s M%d R=%zu shared, per joint nMSE:", set.c_str(), r.opt.name.c_str(), r.M,
                r.opt.joints.size());
    for (double v : s.nmse_all) std::printf(" %.4f", v);
    std::printf("  held-out:");
    for (double v : s.nmse_held) std::printf(" %.4f", v);
    std::printf("  %s\n", extra);
  }
  std::string fs;
  for (const auto& [fusion, s] : r.fusion_scores)
    fs += std::string(fs.empty() ? "" : ",") + "\"" + fusion + "\":" + jscores(s);
  std::vector<double> kt(r.k_trace.begin(), r.k_trace.end());
  char head[512];
  std::snprintf(head, sizeof head,
                "{\"set\":\"%s\",\"kind\":\"%s\",\"name\":\"%s\",\"M\":%d,\"lambda\":%.6g,"
                "\"joints\":[%s],\"K\":%d,\"capacity_hits\":%ld,\"failed_updates\":%ld,"
                "\"train_seconds\":%.6g,\"sizeof\":%zu,",
                set.c_str(), kind, r.opt.name.c_str(), r.M, r.opt.lambda, joints.c_str(), r.K,
                r.capacity_hits, r.failed_updates, r.train_seconds, r.model_bytes);
  out.line(std::string(head) + "\"update_ms\":" + jsum(r.update_ms) +
           ",\"predict_us\":" + jsum(r.predict_us) + ",\"prequential_rmse\":" + jarr(r.preq_rmse) +
           ",\"prequential_nmse\":" + jarr(r.preq_nmse) + ",\"fusion\":{" + fs +
           "},\"k_trace\":" + jarr(kt) + "}");
}

void report_baseline(Out& out, const std::string& set, const std::string& name, const Scores& s,
                     double seconds, const std::string& more) {
  char extra[96];
  std::snprintf(extra, sizeof extra, "time %.1f s %s", seconds, more.c_str());
  print_row(set, name, s, extra);
  out.line("{\"set\":\"" + set + "\",\"kind\":\"baseline\",\"name\":\"" + name +
           "\",\"seconds\":" + std::to_string(seconds) + ",\"scores\":" + jscores(s) + "}");
}

// Linear least squares on the raw inputs (with intercept), per joint.
void linear_baseline(Out& out, const DataSet& ds, const std::vector<int>& joints) {
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::MatrixXd A(ds.train.n, kInputs + 1), B(ds.train.n, static_cast<long>(joints.size()));
  for (int i = 0; i < ds.train.n; ++i) {
    for (int d = 0; d < kInputs; ++d) A(i, d) = ds.train.row(i)[d];
    A(i, kInputs) = 1.0;
    for (std::size_t r = 0; r < joints.size(); ++r)
      B(i, static_cast<long>(r)) = ds.train.row(i)[kInputs + joints[r]];
  }
  const Eigen::MatrixXd W = A.colPivHouseholderQr().solve(B);
  std::vector<double> P(static_cast<std::size_t>(ds.test.n) * joints.size());
  for (int i = 0; i < ds.test.n; ++i) {
    Eigen::RowVectorXd x(kInputs + 1);
    for (int d = 0; d < kInputs; ++d) x(d) = ds.test.row(i)[d];
    x(kInputs) = 1.0;
    const Eigen::RowVectorXd p = x * W;
    for (std::size_t r = 0; r < joints.size(); ++r)
      P[static_cast<std::size_t>(i) * joints.size() + r] = p(static_cast<long>(r));
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report_baseline(out, ds.name,
                  "linear least squares" + std::string(joints.size() > 1 ? " (7 joints)" : ""),
                  score(ds, joints, P), s, "");
}

// Offline exact GP on random subsets (standardised like the stream), hyperparameters fitted on
// each subset's log marginal likelihood; the larger subset starts from the smaller one's fit.
void exact_baselines(Out& out, const DataSet& ds, const Args& a) {
  std::vector<double> mean, sd;
  column_stats(ds.train, mean, sd);
  std::mt19937 rng(a.seed);
  std::vector<int> idx(static_cast<std::size_t>(ds.train.n));
  for (int i = 0; i < ds.train.n; ++i) idx[static_cast<std::size_t>(i)] = i;
  std::shuffle(idx.begin(), idx.end(), rng);
  Eigen::MatrixXd Xs(ds.test.n, kInputs);
  for (int i = 0; i < ds.test.n; ++i)
    for (int d = 0; d < kInputs; ++d)
      Xs(i, d) =
          (ds.test.row(i)[d] - mean[static_cast<std::size_t>(d)]) / sd[static_cast<std::size_t>(d)];
  ExactGpFit h;
  h.log_ell = Eigen::VectorXd::Constant(kInputs, std::log(std::sqrt(double(kInputs))));
  h.log_sf2 = 0.0;
  h.log_sn2 = std::log(0.01);
  const std::size_t c = kInputs;  // joint 1
  for (int n : a.exact) {
    n = std::min(n, ds.train.n);
    Eigen::MatrixXd X(n, kInputs);
    Eigen::VectorXd y(n);
    for (int i = 0; i < n; ++i) {
      const double* row = ds.train.row(idx[static_cast<std::size_t>(i)]);
      for (int d = 0; d < kInputs; ++d)
        X(i, d) = (row[d] - mean[static_cast<std::size_t>(d)]) / sd[static_cast<std::size_t>(d)];
      y(i) = (row[c] - mean[c]) / sd[c];
    }
    // Cost: one NLML evaluation is O(n^3) (K^-1 for the gradient), about 8x dearer at 4,000 than
    // at 2,000 points. So: fit on the first exact_fit_n points of the (random) subset, then refine
    // on the whole subset when it has <= 2,000 points; the 4,000-point GP reuses that fit.
    const bool reuse = h.evaluations > 0;
    if (!reuse) {
      const int nf = std::min(n, a.exact_fit_n);
      h = fit_exact_gp(X.topRows(nf), y.head(nf), h, a.exact_evals);
    }
    double fit_seconds = reuse ? 0.0 : h.fit_seconds;
    int evaluations = reuse ? 0 : h.evaluations;
    if (n <= 2000 && a.exact_refine > 1) {
      h = fit_exact_gp(X, y, h, a.exact_refine);
      fit_seconds += h.fit_seconds;
      evaluations += h.evaluations;
    }
    h.fit_seconds = fit_seconds;
    h.evaluations = evaluations;
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd mu = predict_exact_gp(h, X, y, Xs);
    const double pt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<double> P(static_cast<std::size_t>(ds.test.n));
    for (int i = 0; i < ds.test.n; ++i) P[static_cast<std::size_t>(i)] = mu(i, 0) * sd[c] + mean[c];
    char more[96];
    std::snprintf(more, sizeof more, "(%d NLML evaluations%s, nlml %.1f, predict %.2f s)",
                  h.evaluations, h.evaluations == 0 ? " (previous fit)" : "", h.nlml, pt);
    report_baseline(out, ds.name, "exact GP " + std::to_string(n) + " random", score(ds, {0}, P),
                    h.fit_seconds + pt, more);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!parse(argc, argv, a)) return 2;
  Out out;
  if (!a.json.empty()) {
    out.json.open(a.json);
    if (!out.json) {
      std::fprintf(stderr, "ogpoe-sarcos: cannot write %s\n", a.json.c_str());
      return 2;
    }
  }
  int ran = 0;
  for (const auto& set : split(a.sets)) {
    DataSet ds;
    std::string err;
    if (!load_data_set(a.data_dir, set, ds, err)) {
      std::printf("%s: skipped: %s\n", set.c_str(), err.c_str());
      continue;
    }
    truncate_train(ds, a.rows);
    ++ran;
    std::printf("%s: %d training rows (file order), %d test rows (%d not in the training set)\n",
                ds.name.c_str(), ds.train.n, ds.test.n, ds.n_held_out);
    out.line("{\"set\":\"" + ds.name + "\",\"kind\":\"data\",\"train\":" +
             std::to_string(ds.train.n) + ",\"test\":" + std::to_string(ds.test.n) +
             ",\"held_out\":" + std::to_string(ds.n_held_out) + "}");
    linear_baseline(out, ds, {0});
    for (const auto& v : split(a.variants)) {
      StreamOptions o;
      int M = 50;
      if (!variant(v, o, M)) {
        std::fprintf(stderr, "ogpoe-sarcos: unknown variant '%s'\n", v.c_str());
        return 2;
      }
      StreamResult r;
      run_shape(M, 1, ds, o, r);
      report_stream(out, ds.name, r, "stream");
    }
    if (a.joints7) {
      // All 7 joints: one model with R = 7 shared outputs (one partition, one kernel and one set
      // of inducing inputs per expert: 1/7 of the cost of 7 models; the torques are standardised
      // per joint so one signal variance fits them all).
      linear_baseline(out, ds, {0, 1, 2, 3, 4, 5, 6});
      for (const char* v : {"paper"}) {
        StreamOptions o;
        int M = 50;
        variant(v, o, M);
        o.joints = {0, 1, 2, 3, 4, 5, 6};
        o.all_fusions = false;
        o.name = std::string(v) + "-7joints";
        StreamResult r;
        run_shape(M, 7, ds, o, r);
        report_stream(out, ds.name, r, "joints7");
      }
    }
    if (a.sweep) {
      // Fig. 3: lambda sweep at M = 50, then M sweep at the paper's lambda.
      for (double lam : {3.25, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5, 7.0}) {
        StreamOptions o;
        o.lambda = lam;
        o.all_fusions = false;
        o.prequential = false;
        o.name = "sweep-lambda";
        StreamResult r;
        run_shape(50, 1, ds, o, r);
        report_stream(out, ds.name, r, "sweep_lambda");
      }
      for (int M : {20, 30, 40, 50, 60, 70}) {
        StreamOptions o;
        o.all_fusions = false;
        o.prequential = false;
        o.name = "sweep-M";
        StreamResult r;
        if (!run_shape(M, 1, ds, o, r)) {
          std::printf("M = %d not built (OGPOE_SARCOS_SWEEP_SHAPES=OFF)\n", M);
          continue;
        }
        report_stream(out, ds.name, r, "sweep_M");
      }
    }
    if (!a.exact.empty()) exact_baselines(out, ds, a);
  }
  if (ran == 0) {
    std::fprintf(stderr, "ogpoe-sarcos: no data set could be loaded (see the lines above)\n");
    return 1;
  }
  return 0;
}
