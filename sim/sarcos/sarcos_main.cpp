// ogpoe-sarcos: the SARCOS inverse-dynamics benchmark of issue 6 in one process: the paper's
// protocol (OGPoE paper Section IV-B: whole-training-set standardisation, batches of 100 in file
// order, M = 50, lambda = 3.5), the Fig. 4 baselines computed on the same data in the same run,
// the Fig. 3 sweeps, all 7 joints, prequential error and cost. Human table on stdout, one JSON
// object per result on --json (read by sim/sarcos/plot_sarcos.py). docs/results/sarcos.md.
#include <Eigen/Dense>
#include <algorithm>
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
  std::string data_dir, json, sets = "real,gpml",
                              variants = "default,paper,single,lambda3.0,shared,single+warm1000";
  int rows = 0, test_rows = 0;
  int M = 50;
  bool sweep = false, joints7 = true, theta = false;
  std::vector<int> exact{2000, 4000};
  std::vector<int> nearest;  ///< --near: also score gPoE/rBCM over the n nearest experts
  int exact_evals = 40;      ///< L-BFGS-B evaluations of the NLML on the fit subset
  int exact_fit_n = 1000;    ///< the hyperparameters are fitted on this many of the subset's points
  int exact_refine = 4;      ///< then refined with this many evaluations on subsets <= 2000
  unsigned seed = 1;
  int torque = 0;  ///< 0-based joint whose torque is the target (--torque N, 1-7)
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
    "ogpoe-sarcos [--data-dir DIR] [--sets real,gpml,file:NAME] [--rows N] [--test-rows N]\n"
    "             [--variants LIST] [--sweep] [--no-joints7] [--exact N1,N2|none]\n"
    "             [--exact-evals E] [--exact-fit-n N] [--exact-refine E] [--seed S] [--json OUT]\n"
    "             [--torque N]   (target: joint N's torque, 1-7; default 1)\n"
    "  DIR (or OGPOE_DATA_DIR) holds sarcos_real/ and sarcos/ (see docs/results/sarcos.md).\n"
    "  sets: real, gpml, or file:NAME for DIR/NAME_{train,test}.csv[.gz] in the same 28-column\n"
    "        format (e.g. written by ogpoe-arm-data, docs/arm.md)\n"
    "  variants: default (OgpoeConfig's defaults: reservoir + retrain, warm-up min(50 D, 1000)),\n"
    "            paper (M=50, lambda=3.5, radius rule, l <= 2 lambda), single (lambda=inf, K=1),\n"
    "            shared (lambda 2, theta shared and frozen after 1,000 samples, gPoE of 3 "
    "nearest),\n"
    "            robust (shared, lambda 1.5, capacity policy grow, novelty splits 0.1),\n"
    "            reservoir (robust, theta from a 400-row reservoir, fit deferred, no L-BFGS-B),\n"
    "            coarse (lambda 5, no l cap), noellcap, prior, sqrule,\n"
    "            lambdaX.Y (the paper's variant with lambda X.Y); modifiers joined by '+':\n"
    "            nearN warmN fzitN calN orcN freeze fixz itN priorS noellcap lamX mN\n"
    "            sfmaxX snmaxX ellmaxX (upper bounds of sf2, sn2, l)\n"
    "            jitJ (relative jitter) marginX (inducing inputs within X of the batch)\n"
    "            llX (after the warm-up, partition radius X in shared lengthscales)\n"
    "            grow (capacity policy: the radius grows as the capacity fills)\n"
    "            res (shared theta refitted on a reservoir sample of the stream)\n"
    "            refitsN (at most N refits after the first) resevN (NLML evaluations per fit)\n"
    "            resrowsN (reservoir rows, 2-400; default 100) defer (the reservoir fit\n"
    "            outside the update: run after the batch, its CPU time apart as 'fits')\n"
    "            retrain (a fit while the reservoir holds the whole stream retrains the experts)\n"
    "            novV (novelty splits: latent variance > V x prior at the nearest expert)\n"
    "            nnewN (batches of N after the first, 1-200; default 100)\n"
    "            greedyz (L-BFGS-B moves theta only; Z from the greedy selection)\n"
    "            global / noglobal (the global expert on / off; on in default, needs res)\n"
    "            gateP (the global expert's gate exponent; default 0.25)\n"
    "            grebN (rebuild the global expert every N samples between fits; 0: with fits)\n"
    "  --near N1,N2  also score gPoE/rBCM over the N nearest experts   --theta  print theta\n";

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
    else if (k == "--test-rows")
      a.test_rows = std::atoi(val().c_str());
    else if (k == "--sweep")
      a.sweep = true;
    else if (k == "--near") {
      for (const auto& t : split(val())) a.nearest.push_back(std::atoi(t.c_str()));
    } else if (k == "--theta")
      a.theta = true;
    else if (k == "--no-joints7")
      a.joints7 = false;
    else if (k == "--exact-evals")
      a.exact_evals = std::atoi(val().c_str());
    else if (k == "--exact-fit-n")  // listed in the usage, but refused before
      a.exact_fit_n = std::atoi(val().c_str());
    else if (k == "--exact-refine")
      a.exact_refine = std::atoi(val().c_str());
    else if (k == "--torque") {
      a.torque = std::atoi(val().c_str()) - 1;
      if (a.torque < 0 || a.torque > 6) {
        std::fprintf(stderr, "ogpoe-sarcos: --torque takes 1..7\n");
        return false;
      }
    } else if (k == "--seed")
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
  std::string nlpd;
  if (!s.nlpd_held.empty())
    nlpd = ",\"nlpd_all\":" + jarr(s.nlpd_all) + ",\"nlpd_held\":" + jarr(s.nlpd_held);
  return "{\"rmse_all\":" + jarr(s.rmse_all) + ",\"nmse_all\":" + jarr(s.nmse_all) +
         ",\"rmse_held\":" + jarr(s.rmse_held) + ",\"nmse_held\":" + jarr(s.nmse_held) + nlpd + "}";
}

struct Out {
  std::ofstream json;
  void line(const std::string& s) {
    if (json) json << s << "\n" << std::flush;
  }
};

void print_row(const std::string& set, const std::string& name, const Scores& s,
               const char* extra) {
  char nlpd[48] = "";
  if (!s.nlpd_held.empty()) std::snprintf(nlpd, sizeof nlpd, "  NLPD %.3f", s.nlpd_held[0]);
  std::printf("%-12s %-28s nMSE %.5f (held-out %.5f)  RMSE %.4f (held-out %.4f)%s  %s\n",
              set.c_str(), name.c_str(), s.nmse_all[0], s.nmse_held[0], s.rmse_all[0],
              s.rmse_held[0], nlpd, extra);
  std::fflush(stdout);
}

// Exact-GP hyperparameters (standardised units) fitted on `n` training rows: the first n in
// stream order (a calibration stretch the stream then learns from again), or n random rows
// (an oracle for diagnostics: it has seen the whole trajectory).
ExactGpFit fit_hyper(const DataSet& ds, int n, bool random, unsigned seed, int evals, int torque) {
  std::vector<double> mean, sd;
  column_stats(ds.train, mean, sd);
  n = std::min(n, ds.train.n);
  std::vector<int> idx(static_cast<std::size_t>(ds.train.n));
  for (int i = 0; i < ds.train.n; ++i) idx[static_cast<std::size_t>(i)] = i;
  if (random) {
    std::mt19937 rng(seed);
    std::shuffle(idx.begin(), idx.end(), rng);
  }
  Eigen::MatrixXd X(n, kInputs);
  Eigen::VectorXd y(n);
  const auto c = static_cast<std::size_t>(kInputs + torque);
  for (int i = 0; i < n; ++i) {
    const double* row = ds.train.row(idx[static_cast<std::size_t>(i)]);
    for (int d = 0; d < kInputs; ++d)
      X(i, d) = (row[d] - mean[static_cast<std::size_t>(d)]) / sd[static_cast<std::size_t>(d)];
    y(i) = (row[c] - mean[c]) / sd[c];
  }
  ExactGpFit h;
  h.log_ell = Eigen::VectorXd::Constant(kInputs, std::log(std::sqrt(double(kInputs))));
  h.log_sf2 = 0.0;
  h.log_sn2 = std::log(0.01);
  return fit_exact_gp(X, y, h, evals);
}

void print_theta(const char* what, double log_sf2, const std::vector<double>& log_ell,
                 double log_sn2) {
  std::printf("  theta %-26s sf2 %.3g sn2 %.3g l:", what, std::exp(log_sf2), std::exp(log_sn2));
  for (double v : log_ell) std::printf(" %.3g", std::exp(v));
  std::printf("\n");
}

// Named variants. "paper" is the paper's protocol; the others change one or two things each
// (docs/results/sarcos.md has what each measured). A variant is a base name and modifiers
// joined by '+', e.g. "lambda3.0+near4+cal2000+freeze+it10":
//   nearN  fuse only the N experts nearest the query       itN     L-BFGS-B iterations per update
//   calN   start theta from an exact-GP fit on the first N stream rows (calibration stretch)
//   orcN   ... on N random training rows (oracle: diagnostics only, it sees the whole trajectory)
//   freeze keep theta fixed (ExpertFitOptions::freeze_hyperparameters)   fixz   freeze Z
//   priorS log-theta prior std S                          noellcap  no l <= 2 lambda
//   sfmaxX snmaxX ellmaxX  upper bounds of sf2, sn2, l (standardised units)
//   warmN  theta learnt until N samples, then shared and frozen (OgpoeConfig::
//          shared_hyper_after_samples)                     fzitN   Z iterations after that
struct Calibration {
  std::vector<std::pair<std::string, ExactGpFit>> fits;
  const DataSet* ds = nullptr;
  int evals = 40;
  int torque = 0;
  const ExactGpFit& get(int n, bool random) {
    const std::string key = (random ? "orc" : "cal") + std::to_string(n);
    for (const auto& [k, f] : fits)
      if (k == key) return f;
    fits.emplace_back(key, fit_hyper(*ds, n, random, 1, evals, torque));
    const ExactGpFit& f = fits.back().second;
    std::printf("  %s: exact-GP fit on %d %s rows, %d NLML evaluations, %.1f s\n", key.c_str(), n,
                random ? "random" : "first", f.evaluations, f.fit_seconds);
    print_theta(key.c_str(), f.log_sf2,
                std::vector<double>(f.log_ell.data(), f.log_ell.data() + f.log_ell.size()),
                f.log_sn2);
    return f;
  }
};

bool variant(const std::string& spec, StreamOptions& o, int& M, Calibration* cal) {
  o = StreamOptions{};
  o.name = spec;
  M = 50;
  const std::vector<std::string> parts = [&] {
    std::vector<std::string> p;
    std::stringstream ss(spec);
    std::string t;
    while (std::getline(ss, t, '+'))
      if (!t.empty()) p.push_back(t);
    return p;
  }();
  if (parts.empty()) return false;
  const std::string& v = parts[0];
  if (v == "paper") {
  } else if (v == "single") {  // lambda = infinity: one streaming expert sees every sample
    o.lambda = 1e9;
    o.kmax = 1;
    o.initial_lengthscale = 3.5;  // the paper's experts start at l = lambda = 3.5
    o.all_fusions = false;
  } else if (v == "shared") {
    // The best fully online variant measured (docs/results/sarcos.md): lambda 2, theta learnt
    // by the experts over the first 1,000 samples then shared and frozen (greedy Z, closed-form
    // q(u) afterwards), gPoE over the 3 nearest experts.
    o.lambda = 2.0;
    o.shared_hyper_after = 1000;
    o.fusion_nearest = 3;
  } else if (v == "robust") {
    o = robust_options();  // issue 14 (docs/results/robots.md)
    o.name = spec;
  } else if (v == "reservoir") {
    o = reservoir_options();  // issue 14 (docs/results/robots.md)
    o.name = spec;
  } else if (v == "default") {
    o = default_options();  // OgpoeConfig's defaults (docs/model.md)
    o.name = spec;
  } else if (v == "noellcap") {
    o.ell_bound_from_lambda = false;
  } else if (v == "prior") {
    o.log_prior_std = 1.0;
  } else if (v == "sqrule") {
    o.rule = ogpoe::DpMeansRule::SquaredDistance;
  } else if (v == "coarse") {  // measured worse: K 27, nMSE 0.134 (docs/results/sarcos.md)
    o.ell_bound_from_lambda = false;
    o.lambda = 5.0;
  } else if (v.rfind("lambda", 0) == 0) {
    o.lambda = std::atof(v.c_str() + 6);
    if (!(o.lambda > 0)) return false;
  } else {
    return false;
  }
  auto num = [](const std::string& t, std::size_t skip) { return std::atof(t.c_str() + skip); };
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string& t = parts[i];
    if (t.rfind("near", 0) == 0) {
      o.fusion_nearest = static_cast<int>(num(t, 4));
    } else if (t.rfind("cal", 0) == 0 || t.rfind("orc", 0) == 0) {
      if (cal == nullptr) return false;
      const ExactGpFit& f = cal->get(static_cast<int>(num(t, 3)), t[0] == 'o');
      o.hyper_log_ell.assign(f.log_ell.data(), f.log_ell.data() + f.log_ell.size());
      o.hyper_log_sf2 = f.log_sf2;
      o.hyper_log_sn2 = f.log_sn2;
      o.initial_lengthscale = 0.0;
    } else if (t.rfind("warm", 0) == 0) {
      o.shared_hyper_after = static_cast<long>(num(t, 4));
    } else if (t.rfind("sfmax", 0) == 0) {
      o.signal_variance_upper = num(t, 5);
    } else if (t.rfind("snmax", 0) == 0) {
      o.noise_variance_upper = num(t, 5);
    } else if (t.rfind("ellmax", 0) == 0) {
      o.lengthscale_upper = num(t, 6);
    } else if (t.rfind("fzit", 0) == 0) {
      o.frozen_iterations = static_cast<int>(num(t, 4));
    } else if (t == "freeze") {
      o.freeze_hyper = true;
    } else if (t == "fixz") {
      o.freeze_inducing = true;
    } else if (t == "noellcap") {
      o.ell_bound_from_lambda = false;
    } else if (t.rfind("it", 0) == 0) {
      o.max_iterations = static_cast<int>(num(t, 2));
    } else if (t.rfind("prior", 0) == 0) {
      o.log_prior_std = num(t, 5);
    } else if (t == "greedyz") {
      o.optimize_inducing = false;
    } else if (t.rfind("nnew", 0) == 0) {  // N_new: batch size after the first batch
      o.batch = static_cast<int>(num(t, 4));
      if (o.batch < 1 || o.batch > kMaxBatch) return false;
    } else if (t == "res") {
      o.reservoir = true;
    } else if (t.rfind("nov", 0) == 0) {
      o.novelty = num(t, 3);
    } else if (t.rfind("refits", 0) == 0) {
      o.reservoir_refits = static_cast<int>(num(t, 6));
    } else if (t == "defer") {
      o.reservoir_deferred = true;
    } else if (t == "retrain") {
      o.reservoir_retrain = true;
    } else if (t == "global" || t == "noglobal") {
      o.global_expert = t == "global";
    } else if (t.rfind("gate", 0) == 0) {
      o.global_gate = num(t, 4);
    } else if (t.rfind("greb", 0) == 0) {
      o.global_rebuild = static_cast<long>(num(t, 4));
    } else if (t.rfind("resrows", 0) == 0) {
      o.reservoir_rows = static_cast<int>(num(t, 7));
      if (o.reservoir_rows < 2 || o.reservoir_rows > 400) return false;
    } else if (t.rfind("resev", 0) == 0) {
      o.reservoir_evals = static_cast<int>(num(t, 5));
    } else if (t == "grow") {
      o.grow_radius = true;
    } else if (t.rfind("ll", 0) == 0) {
      o.lambda_lengthscales = num(t, 2);
    } else if (t.rfind("jit", 0) == 0) {
      o.jitter = num(t, 3);
    } else if (t.rfind("margin", 0) == 0) {
      o.inducing_margin = num(t, 6);
    } else if (t.rfind("lam", 0) == 0) {
      o.lambda = num(t, 3);
    } else if (t.rfind("m", 0) == 0) {
      M = static_cast<int>(num(t, 1));
    } else {
      return false;
    }
  }
  return true;
}

// Per-dimension median of each expert's theta (and its spread): compare with the exact GP's.
void print_expert_theta(const StreamResult& r) {
  if (r.theta.empty()) return;
  const std::size_t cols = r.theta[0].size();
  std::vector<double> med(cols), lo(cols), hi(cols);
  for (std::size_t c = 0; c < cols; ++c) {
    std::vector<double> v;
    for (const auto& t : r.theta) v.push_back(t[c]);
    std::sort(v.begin(), v.end());
    med[c] = v[v.size() / 2];
    lo[c] = v[v.size() / 10];
    hi[c] = v[(v.size() * 9) / 10];
  }
  std::vector<double> ell(med.begin() + 1, med.begin() + 1 + kInputs);
  print_theta((r.opt.name + " median").c_str(), med[0], ell, med[kInputs + 1]);
  std::vector<double> ello(lo.begin() + 1, lo.begin() + 1 + kInputs);
  std::vector<double> ellhi(hi.begin() + 1, hi.begin() + 1 + kInputs);
  print_theta("  p10", lo[0], ello, lo[kInputs + 1]);
  print_theta("  p90", hi[0], ellhi, hi[kInputs + 1]);
  std::printf("  samples per expert: median %.0f, p10 %.0f, p90 %.0f\n", med[cols - 1],
              lo[cols - 1], hi[cols - 1]);
  if (!r.global_theta.empty()) {
    const auto& g = r.global_theta;
    print_theta((r.opt.name + " global").c_str(), g[0],
                std::vector<double>(g.begin() + 1, g.begin() + 1 + kInputs), g[kInputs + 1]);
    std::printf("  global expert: %.0f inducing inputs\n", g[kInputs + 2]);
  }
}

void report_stream(Out& out, const std::string& set, const StreamResult& r, const char* kind) {
  char fits[96] = "";
  if (r.fits > 0)
    std::snprintf(fits, sizeof fits, "  fits %d CPU ms %.0f/%.0f", r.fits, r.fit_cpu_ms.median,
                  r.fit_cpu_ms.max);
  char extra[384];
  std::snprintf(
      extra, sizeof extra,
      "K %d hits %ld  train %.1f s (CPU %.1f s)  update ms %.1f/%.1f/%.1f (CPU %.2f/%.1f/%.1f)  "
      "predict us %.1f  preq nMSE %.4f%s",
      r.K, r.capacity_hits, r.train_seconds, r.train_cpu_seconds, r.update_ms.median,
      r.update_ms.p99, r.update_ms.max, r.update_cpu_ms.median, r.update_cpu_ms.p99,
      r.update_cpu_ms.max, r.predict_us.median, r.preq_nmse.empty() ? 0.0 : r.preq_nmse[0], fits);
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
                "\"train_seconds\":%.6g,\"train_cpu_seconds\":%.6g,\"sizeof\":%zu,",
                set.c_str(), kind, r.opt.name.c_str(), r.M, r.opt.lambda, joints.c_str(), r.K,
                r.capacity_hits, r.failed_updates, r.train_seconds, r.train_cpu_seconds,
                r.model_bytes);
  out.line(std::string(head) + "\"update_ms\":" + jsum(r.update_ms) + ",\"update_cpu_ms\":" +
           jsum(r.update_cpu_ms) + ",\"experts_updated\":" + jsum(r.experts_updated) +
           ",\"fits\":" + std::to_string(r.fits) + ",\"fit_cpu_ms\":" + jsum(r.fit_cpu_ms) +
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
  const auto c = static_cast<std::size_t>(kInputs + a.torque);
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
    report_baseline(out, ds.name, "exact GP " + std::to_string(n) + " random",
                    score(ds, {a.torque}, P), h.fit_seconds + pt, more);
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
    truncate_test(ds, a.test_rows);
    ++ran;
    std::printf("%s: %d training rows (file order), %d test rows (%d not in the training set)\n",
                ds.name.c_str(), ds.train.n, ds.test.n, ds.n_held_out);
    out.line("{\"set\":\"" + ds.name + "\",\"kind\":\"data\",\"train\":" +
             std::to_string(ds.train.n) + ",\"test\":" + std::to_string(ds.test.n) +
             ",\"held_out\":" + std::to_string(ds.n_held_out) + "}");
    linear_baseline(out, ds, {a.torque});
    Calibration cal;
    cal.ds = &ds;
    cal.evals = a.exact_evals;
    cal.torque = a.torque;
    for (const auto& v : split(a.variants)) {
      StreamOptions o;
      int M = 50;
      if (!variant(v, o, M, &cal)) {
        std::fprintf(stderr, "ogpoe-sarcos: unknown variant '%s'\n", v.c_str());
        return 2;
      }
      o.nearest_scores = a.nearest;
      o.joints = {a.torque};
      StreamResult r;
      if (!run_shape(M, 1, ds, o, r)) {
        std::printf("%s: M = %d not built (OGPOE_SARCOS_SWEEP_SHAPES=OFF)\n", v.c_str(), M);
        continue;
      }
      report_stream(out, ds.name, r, "stream");
      if (a.theta) print_expert_theta(r);
    }
    if (a.joints7) {
      // All 7 joints: one model with R = 7 shared outputs (one partition, one kernel and one set
      // of inducing inputs per expert: 1/7 of the cost of 7 models; the torques are standardised
      // per joint so one signal variance fits them all).
      linear_baseline(out, ds, {0, 1, 2, 3, 4, 5, 6});
      for (const char* v : {"paper", "shared"}) {
        StreamOptions o;
        int M = 50;
        variant(v, o, M, nullptr);
        o.joints = {0, 1, 2, 3, 4, 5, 6};
        o.all_fusions = false;
        o.name = std::string(v) + "-7joints";
        StreamResult r;
        run_shape(M, 7, ds, o, r);
        report_stream(out, ds.name, r, "joints7");
      }
    }
    if (a.sweep) {
      // Fig. 3: for the paper's variant and the shared-theta variant, the lambda sweep at M = 50,
      // then the M sweep at the lambda with the lowest RMSE in that sweep. The paper's range is
      // [3.25, 7]; the shared variant's best lambda is below it, so its sweep starts at 1.5.
      struct Sweep {
        const char* base;
        std::vector<double> lambdas;
      };
      const Sweep sweeps[] = {{"paper", {3.25, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5, 7.0}},
                              {"shared", {1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0}}};
      for (const Sweep& sw : sweeps) {
        double best_lambda = 0.0, best_rmse = 1e300;
        for (double lam : sw.lambdas) {
          StreamOptions o;
          int M = 50;
          variant(sw.base, o, M, nullptr);
          o.lambda = lam;
          o.all_fusions = false;
          o.prequential = false;
          o.name = std::string("sweep-lambda-") + sw.base;
          StreamResult r;
          run_shape(50, 1, ds, o, r);
          report_stream(out, ds.name, r, "sweep_lambda");
          if (r.fusion_scores[0].second.rmse_all[0] < best_rmse) {
            best_rmse = r.fusion_scores[0].second.rmse_all[0];
            best_lambda = lam;
          }
        }
        std::printf("%s: best lambda %.3g (RMSE %.4f): M sweep there\n", sw.base, best_lambda,
                    best_rmse);
        for (int M : {20, 30, 40, 50, 60, 70}) {
          StreamOptions o;
          int m50 = 50;
          variant(sw.base, o, m50, nullptr);
          o.lambda = best_lambda;
          o.all_fusions = false;
          o.prequential = false;
          o.name = std::string("sweep-M-") + sw.base;
          StreamResult r;
          if (!run_shape(M, 1, ds, o, r)) {
            std::printf("M = %d not built (OGPOE_SARCOS_SWEEP_SHAPES=OFF)\n", M);
            continue;
          }
          report_stream(out, ds.name, r, "sweep_M");
        }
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
