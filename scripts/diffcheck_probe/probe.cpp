// Diagnostic probe (issue 17, cause 9): replays ogpoe on a 1-D stream, logs every expert update
// and dumps one update's inputs as JSON. Not part of the project.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>
#include "ogpoe/ogpoe_model.hpp"
using namespace ogpoe;
constexpr int D = 1, M = 10, R = 1, K = 32, B = 200;
using Model = OgpoeModel<D, M, R, K, B>;
using Trainer = ExpertTrainer<D, M, R, B>;
using Ex = SparseGpExpert<D, M, R>;

static void rd(const char* p, std::vector<double>& x, std::vector<double>& y) {
  std::ifstream f(p);
  std::string l;
  while (std::getline(f, l)) {
    if (l.empty()) continue;
    std::stringstream s(l);
    std::string a, b;
    std::getline(s, a, ',');
    std::getline(s, b, ',');
    x.push_back(std::stod(a));
    y.push_back(std::stod(b));
  }
}
static void th(const GpHyperparameters<D>& h, char* buf) {
  std::snprintf(buf, 200, "sf2 %.4g ell %.4g sn2 %.4g", std::exp(h.kernel.log_sf2),
                std::exp(h.kernel.log_ell(0)), std::exp(h.log_sn2));
}
template <class V>
static void jarr(FILE* f, const char* name, const V& v, int n) {
  std::fprintf(f, "\"%s\": [", name);
  for (int i = 0; i < n; ++i) std::fprintf(f, "%s%.17g", i ? "," : "", v[i]);
  std::fprintf(f, "],\n");
}
int main(int argc, char** argv) {
  const char* train = argv[1];
  const char* test = argv[2];
  int dump_batch = argc > 3 ? std::atoi(argv[3]) : -1;
  int dump_k = argc > 4 ? std::atoi(argv[4]) : -1;
  const char* dump_path = argc > 5 ? argv[5] : "dump.json";
  int max_iter = std::getenv("MAXIT") ? std::atoi(std::getenv("MAXIT")) : 30;
  int max_ev = std::getenv("MAXEV") ? std::atoi(std::getenv("MAXEV")) : 60;
  double lam = std::getenv("LAM") ? std::atof(std::getenv("LAM")) : 0.5;
  std::vector<double> x, y, xt, yt;
  rd(train, x, y);
  rd(test, xt, yt);
  auto model = std::make_unique<Model>();
  Model::Config cfg = Model::Config::paper();
  cfg.lambda = lam;
  cfg.fit.max_iterations = max_iter;
  cfg.fit.max_evaluations = max_ev;
  if (model->configure(cfg) != Status::Ok) return 2;
  auto prev = std::make_unique<Model>();
  auto trainer = std::make_unique<Trainer>();
  ExpertFitOptions fo = cfg.fit;
  fo.lengthscale_upper = std::fmin(fo.lengthscale_upper, 2 * lam);
  int pos = 0, bi = 0;
  const int n = (int)x.size();
  char b1[200], b2[200];
  while (pos < n) {
    const int b = std::min(20, n - pos);
    *prev = *model;
    BatchReport rep;
    model->add_batch(&x[pos], &y[pos], b, &rep);
    if (bi > 0) {
      // replay the assignment (radius rule, means fixed, new clusters at their sample)
      std::vector<double> mu;
      for (int k = 0; k < prev->experts(); ++k) mu.push_back(prev->cluster_mean(k)(0));
      const int existing = (int)mu.size();
      std::vector<int> asg(b), parent;
      for (int i = 0; i < b; ++i) {
        double xi = x[pos + i];
        int bk = 0;
        double bd = 1e300;
        for (int k = 0; k < (int)mu.size(); ++k) {
          double d = (xi - mu[k]) * (xi - mu[k]);
          if (d < bd) {
            bd = d;
            bk = k;
          }
        }
        if (std::sqrt(bd) > lam) {
          mu.push_back(xi);
          int pk = 0;
          double pd = 1e300;
          for (int k = 0; k < existing; ++k) {
            double d = (xi - mu[k]) * (xi - mu[k]);
            if (d < pd) {
              pd = d;
              pk = k;
            }
          }
          parent.push_back(pk);
          bk = (int)mu.size() - 1;
        }
        asg[i] = bk;
      }
      for (int k = 0; k < (int)mu.size(); ++k) {
        std::vector<double> X, Y;
        for (int i = 0; i < b; ++i)
          if (asg[i] == k) {
            X.push_back(x[pos + i]);
            Y.push_back(y[pos + i]);
          }
        if (X.empty()) continue;
        Ex e = k < existing ? prev->expert(k) : prev->expert(parent[k - existing]);
        const Ex before = e;
        ExpertUpdateReport ur;
        Status st = trainer->update(e, X.data(), Y.data(), (int)X.size(), fo, &ur);
        const Ex& me = model->expert(k);
        double dth = std::fabs(me.hyper.log_sn2 - e.hyper.log_sn2) +
                     std::fabs(me.hyper.kernel.log_sf2 - e.hyper.kernel.log_sf2);
        th(before.hyper, b1);
        th(e.hyper, b2);
        std::printf(
            "batch %2d k %2d%s n %2d x [%.3f,%.3f] | %s -> %s | F %.6g it %d ev %d st %d ok %d%s\n",
            bi, k,
            k >= existing ? (" new<-" + std::to_string(parent[k - existing])).c_str() : "       ",
            (int)X.size(), X.front(), X.back(), b1, b2, ur.free_energy, ur.iterations,
            ur.evaluations, ur.optimizer_status, (int)st, dth < 1e-12 ? "" : " MISMATCH");
        if (bi == dump_batch && k == dump_k) {
          FILE* f = std::fopen(dump_path, "w");
          std::fprintf(f, "{\n");
          jarr(f, "Za", before.Z.data(), D * M);
          jarr(f, "Pa", before.P.data(), M * M);
          jarr(f, "Ha", before.H.data(), M * R);
          std::fprintf(f, "\"const_a\": %.17g,\n", before.const_term);
          double t0[3] = {before.hyper.kernel.log_sf2, before.hyper.kernel.log_ell(0),
                          before.hyper.log_sn2};
          jarr(f, "theta0", t0, 3);
          jarr(f, "X", X.data(), (int)X.size());
          jarr(f, "Y", Y.data(), (int)Y.size());
          double t1[3] = {e.hyper.kernel.log_sf2, e.hyper.kernel.log_ell(0), e.hyper.log_sn2};
          jarr(f, "theta_ours", t1, 3);
          jarr(f, "Z_ours", e.Z.data(), D * M);
          // greedy Z0 = a zero-iteration update
          Ex e0 = before;
          ExpertFitOptions f0 = fo;
          f0.max_iterations = 0;
          ExpertUpdateReport u0;
          trainer->update(e0, X.data(), Y.data(), (int)X.size(), f0, &u0);
          jarr(f, "Z0", e0.Z.data(), D * M);
          {
            auto& bd = trainer->bound();
            OnlineBound<D, M, R, B>::Gradient g;
            double F0 = 0;
            bd.evaluate(before.hyper, e0.Z, 1e-6, F0, &g);
            double gt[3] = {g.log_sf2, g.log_ell(0), g.log_sn2};
            jarr(f, "grad0_theta", gt, 3);
            jarr(f, "grad0_Z", g.Z.data(), D * M);
            std::fprintf(f, "\"F0_eval\": %.17g,\n", F0);
            // the optimiser's trajectory, the trainer's objective -F/(nR)
            using Opt = Lbfgsb<3 + D * M>;
            using V = Opt::Vector;
            static Opt opt;
            V xv, lo, hi;
            xv << before.hyper.kernel.log_sf2, before.hyper.kernel.log_ell(0), before.hyper.log_sn2,
                Eigen::Map<const Eigen::Matrix<double, D * M, 1>>(e0.Z.data());
            lo.setConstant(-INFINITY);
            hi.setConstant(INFINITY);
            lo(0) = std::log(fo.signal_variance_lower);
            hi(0) = std::log(fo.signal_variance_upper);
            lo(1) = std::log(fo.lengthscale_lower);
            hi(1) = std::log(fo.lengthscale_upper);
            lo(2) = std::log(fo.noise_variance_lower);
            hi(2) = std::log(fo.noise_variance_upper);
            const double scale = std::getenv("NOSCALE") ? 1.0 : 1.0 / X.size();
            std::fprintf(f, "\"traj\": [");
            int cnt = 0;
            auto obj = [&](const V& xx, V& gg) {
              GpHyperparameters<D> h;
              h.kernel.log_sf2 = xx(0);
              h.kernel.log_ell(0) = xx(1);
              h.log_sn2 = xx(2);
              Eigen::Matrix<double, D, M> Z =
                  Eigen::Map<const Eigen::Matrix<double, D, M>>(xx.data() + 3);
              double FF = 0;
              OnlineBound<D, M, R, B>::Gradient gr;
              if (!bd.evaluate(h, Z, 1e-6, FF, &gr)) {
                gg.setZero();
                return std::nan("");
              }
              gg(0) = -gr.log_sf2;
              gg(1) = -gr.log_ell(0);
              gg(2) = -gr.log_sn2;
              for (int j = 0; j < M; ++j) gg(3 + j) = -gr.Z(0, j);
              gg *= scale;
              std::fprintf(f, "%s[%.17g,%.17g,%.17g,%.17g]", cnt++ ? "," : "", FF, xx(0), xx(1),
                           xx(2));
              return -FF * scale;
            };
            LbfgsbOptions lo2;
            lo2.max_iterations = fo.max_iterations;
            lo2.max_evaluations = fo.max_evaluations;
            lo2.factr = fo.factr;
            lo2.pgtol = fo.pgtol;
            const auto res = opt.minimize(obj, xv, lo, hi, lo2);
            std::fprintf(f, "],\n\"traj_status\": %d, \"traj_iter\": %d,\n", (int)res.status,
                         res.iterations);
          }
          std::fprintf(f, "\"F_ours\": %.17g, \"F0_ours\": %.17g, \"lam\": %.17g}\n",
                       ur.free_energy, u0.free_energy, lam);
          std::fclose(f);
        }
      }
    } else {
      th(model->expert(0).hyper, b1);
      std::printf("batch  0 init | %s F %.6g\n", b1, rep.free_energy);
    }
    pos += b;
    ++bi;
  }
  double se = 0;
  for (size_t i = 0; i < xt.size(); ++i) {
    auto p = model->predict(&xt[i]);
    se += (p.mean(0) - yt[i]) * (p.mean(0) - yt[i]);
  }
  std::printf("K %d RMSE %.5f\n", model->experts(), std::sqrt(se / xt.size()));
}
