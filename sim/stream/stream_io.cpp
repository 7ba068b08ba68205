#include "stream_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "ogpoe/model/defaults.hpp"

namespace {

bool parse_int(const char* s, int& out) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < -1000000000L || v > 1000000000L) return false;
  out = static_cast<int>(v);
  return true;
}
bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s, &end);
  return errno == 0 && end != s && *end == '\0';
}
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) parts.push_back(item);
  return parts;
}

}  // namespace

const char* stream_usage() {
  return "usage: ogpoe-stream --train FILE --test FILE --dim D [--targets C1[,C2,...]] --M M\n"
         "                    [--lambda L] --batch B [--init N] [--kmax K] [--standardize]\n"
         "                    [--fusion gpoe|nle|poe|bcm|rbcm|moe] [--max-iter I]\n"
         "                    [--freeze z|hyper|z,hyper] [--hyper SF2,L1,...,LD,SN2]\n"
         "                    [--inducing FILE] [--prequential] [--seed S]\n"
         "                    [--predictions OUT.csv] [--quiet] [--jitter J] [--max-evals E]\n"
         "                    [--shared-after W] [--frozen-iter I] [--fusion-nearest N]\n"
         "                    [--capacity-policy nearest|grow] [--lambda-lengthscales L]\n"
         "                    [--hyper-from-reservoir] [--reservoir-rows N] [--novelty V]\n"
         "                    [--defer-fit] [--retrain]\n"
         "                    [--config default|paper|robust|reservoir]\n"
         "                    [--forgetting G] [--greedy-z] [--prior-std S] [--global on|off]\n"
         "                    [--global-gate P] [--global-rebuild N]\n"
         "  --config default (without --config): lambda 1.5 (standardised units), theta shared\n"
         "  after min(50 D, 1000) samples (--shared-after), fitted on a 400-row reservoir\n"
         "  (--hyper-from-reservoir --reservoir-rows 400) at that count and each doubling,\n"
         "  outside the update (--defer-fit), experts retrained while the reservoir holds the\n"
         "  stream (--retrain), no L-BFGS-B (--max-iter 0), fusion over the 3 nearest experts\n"
         "  (--fusion-nearest 3), capacity policy grow, novelty splits at 0.1 (--novelty),\n"
         "  a global expert fused with them (--global on; off in the other configurations);\n"
         "  each unless given (docs/stream.md). robust: lambda 1.5, --shared-after 1000,\n"
         "  --fusion-nearest 3, grow, --novelty 0.1 (theta learnt by L-BFGS-B until shared);\n"
         "  reservoir: robust with --hyper-from-reservoir --reservoir-rows 400 --defer-fit\n"
         "  --max-iter 0; paper: the paper's algorithm, the flags as given (--lambda needed).\n"
         "Learns online from the training CSV (file order, batches of B after the first N\n"
         "initialising rows) and evaluates on the test CSV. Prints one JSON object on the last\n"
         "line of stdout; progress goes to stderr. The algorithm is deterministic: --seed is\n"
         "accepted for script compatibility and echoed in the JSON.\n";
}

bool parse_stream_args(int argc, char** argv, StreamArgs& a, std::string& error, bool& help) {
  help = false;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&](const char*& v) {
      if (i + 1 >= argc) {
        error = "missing value after " + k;
        return false;
      }
      v = argv[++i];
      return true;
    };
    const char* v = nullptr;
    if (k == "--help" || k == "-h") {
      help = true;
      return true;
    } else if (k == "--standardize") {
      a.standardize = true;
    } else if (k == "--prequential") {
      a.prequential = true;
    } else if (k == "--quiet") {
      a.quiet = true;
    } else if (k == "--train") {
      if (!value(v)) return false;
      a.train = v;
    } else if (k == "--test") {
      if (!value(v)) return false;
      a.test = v;
    } else if (k == "--inducing") {
      if (!value(v)) return false;
      a.inducing = v;
    } else if (k == "--predictions") {
      if (!value(v)) return false;
      a.predictions = v;
    } else if (k == "--fusion") {
      if (!value(v)) return false;
      a.fusion = v;
      static const char* ok[] = {"gpoe", "nle", "poe", "bcm", "rbcm", "moe"};
      if (std::none_of(std::begin(ok), std::end(ok),
                       [&](const char* o) { return a.fusion == o; })) {
        error = "--fusion must be one of gpoe|nle|poe|bcm|rbcm|moe, got '" + a.fusion + "'";
        return false;
      }
    } else if (k == "--freeze") {
      if (!value(v)) return false;
      for (const std::string& part : split(v, ',')) {
        if (part == "z") {
          a.freeze_z = true;
        } else if (part == "hyper") {
          a.freeze_hyper = true;
        } else {
          error = "--freeze takes z, hyper or z,hyper; got '" + std::string(v) + "'";
          return false;
        }
      }
    } else if (k == "--targets") {
      if (!value(v)) return false;
      a.targets.clear();
      for (const std::string& part : split(v, ',')) {
        int c = 0;
        if (!parse_int(part.c_str(), c) || c < 1) {
          error = "--targets: '" + part + "' is not a 1-based column number";
          return false;
        }
        a.targets.push_back(c);
      }
    } else if (k == "--hyper") {
      if (!value(v)) return false;
      a.hyper.clear();
      for (const std::string& part : split(v, ',')) {
        double d = 0.0;
        if (!parse_double(part.c_str(), d) || !(d > 0.0)) {
          error = "--hyper: '" + part + "' is not a positive number";
          return false;
        }
        a.hyper.push_back(d);
      }
    } else if (k == "--jitter") {
      if (!value(v)) return false;
      if (!parse_double(v, a.jitter) || !(a.jitter >= 0.0) || !std::isfinite(a.jitter)) {
        error = "--jitter must be a number >= 0";
        return false;
      }
    } else if (k == "--capacity-policy") {
      if (!value(v)) return false;
      const std::string p = v;
      if (p != "nearest" && p != "grow") {
        error = "--capacity-policy takes nearest or grow; got '" + p + "'";
        return false;
      }
      a.grow_radius = p == "grow";
    } else if (k == "--config") {
      if (!value(v)) return false;
      a.config = v;
      if (a.config != "default" && a.config != "paper" && a.config != "robust" &&
          a.config != "reservoir") {
        error = "--config takes default, paper, robust or reservoir; got '" + a.config + "'";
        return false;
      }
    } else if (k == "--global") {
      if (!value(v)) return false;
      const std::string g = v;
      if (g != "on" && g != "off") {
        error = "--global takes on or off; got '" + g + "'";
        return false;
      }
      a.global = g == "on" ? 1 : 0;
    } else if (k == "--global-gate") {
      if (!value(v)) return false;
      if (!parse_double(v, a.global_gate) || !(a.global_gate >= 0.0) ||
          !std::isfinite(a.global_gate)) {
        error = "--global-gate must be a number >= 0";
        return false;
      }
    } else if (k == "--greedy-z") {
      a.greedy_z = true;
    } else if (k == "--prior-std") {
      if (!value(v)) return false;
      if (!parse_double(v, a.prior_std) || !(a.prior_std >= 0.0) || !std::isfinite(a.prior_std)) {
        error = "--prior-std must be a number >= 0";
        return false;
      }
    } else if (k == "--forgetting") {
      if (!value(v)) return false;
      if (!parse_double(v, a.forgetting) || !(a.forgetting > 0.0 && a.forgetting <= 1.0)) {
        error = "--forgetting must be in (0, 1]";
        return false;
      }
    } else if (k == "--hyper-from-reservoir") {
      a.hyper_from_reservoir = true;
    } else if (k == "--defer-fit") {
      a.defer_fit = true;
    } else if (k == "--retrain") {
      a.retrain = true;
    } else if (k == "--reservoir-rows") {
      if (!value(v)) return false;
      if (!parse_int(v, a.reservoir_rows) || a.reservoir_rows < 2 || a.reservoir_rows > 400) {
        error = "--reservoir-rows must be an integer in [2, 400]";
        return false;
      }
    } else if (k == "--lambda-lengthscales" || k == "--novelty") {
      if (!value(v)) return false;
      double& dst = k == "--novelty" ? a.novelty : a.lambda_lengthscales;
      const bool ok = parse_double(v, dst) && std::isfinite(dst) && dst >= 0.0 &&
                      (k != "--novelty" || dst <= 1.0);
      if (!ok) {
        error = k + (k == "--novelty" ? " must be in [0, 1]" : " must be a number >= 0");
        return false;
      }
    } else if (k == "--lambda") {
      if (!value(v)) return false;
      if (!parse_double(v, a.lambda) || !(a.lambda > 0.0)) {
        error = "--lambda must be a positive number";
        return false;
      }
    } else {
      int* target = nullptr;
      long* ltarget = nullptr;
      if (k == "--dim")
        target = &a.dim;
      else if (k == "--M")
        target = &a.M;
      else if (k == "--batch")
        target = &a.batch;
      else if (k == "--init")
        target = &a.init;
      else if (k == "--kmax")
        target = &a.kmax;
      else if (k == "--max-iter")
        target = &a.max_iter;
      else if (k == "--max-evals")
        target = &a.max_evals;
      else if (k == "--shared-after")
        target = &a.shared_after;
      else if (k == "--frozen-iter")
        target = &a.frozen_iter;
      else if (k == "--fusion-nearest")
        target = &a.fusion_nearest;
      else if (k == "--global-rebuild")
        target = &a.global_rebuild;
      else if (k == "--seed")
        ltarget = &a.seed;
      if (target == nullptr && ltarget == nullptr) {
        error = "unknown option '" + k + "' (see --help)";
        return false;
      }
      if (!value(v)) return false;
      int x = 0;
      if (!parse_int(v, x)) {
        error = k + " needs an integer, got '" + std::string(v) + "'";
        return false;
      }
      if (target != nullptr)
        *target = x;
      else
        *ltarget = x;
    }
  }
  if (a.train.empty() || a.test.empty()) {
    error = "--train and --test are required";
    return false;
  }
  const bool is_default = a.config == "default";
  if (is_default || a.config == "robust" || a.config == "reservoir") {
    // The values of OgpoeConfig's defaults and sarcos::robust_options / reservoir_options
    // (sim/sarcos/sarcos_run.hpp).
    if (!(a.lambda > 0.0)) a.lambda = 1.5;
    if (a.shared_after == 0)
      a.shared_after = is_default ? static_cast<int>(ogpoe::default_warm_up(a.dim)) : 1000;
    if (a.fusion_nearest == 0) a.fusion_nearest = 3;
    if (a.novelty == 0.0) a.novelty = 0.1;
    a.grow_radius = true;
  }
  if (is_default) a.retrain = true;
  if (is_default || a.config == "reservoir") {
    a.hyper_from_reservoir = true;
    a.defer_fit = true;
    if (a.reservoir_rows == 0) a.reservoir_rows = 400;
    if (a.max_iter < 0) a.max_iter = 0;
  }
  if (a.reservoir_rows == 0) a.reservoir_rows = 100;
  if (a.global < 0) a.global = is_default ? 1 : 0;
  if (a.global == 1 && !a.hyper_from_reservoir) {
    error = "--global on needs the reservoir fit (--hyper-from-reservoir, or --config default)";
    return false;
  }
  if (a.dim < 1 || a.M < 1 || a.batch < 1 || !(a.lambda > 0.0)) {
    error = "--dim, --M, --batch (positive integers) and --lambda (positive) are required";
    return false;
  }
  if (a.targets.empty()) a.targets.push_back(a.dim + 1);
  if (a.init < 0) a.init = 2 * a.M;
  if (a.global_rebuild == kGlobalRebuildUnset)
    a.global_rebuild = static_cast<int>(ogpoe::default_global_rebuild(a.dim));
  if (a.global_rebuild < 0) {
    error = "--global-rebuild must be >= 0 (0: only with the fits)";
    return false;
  }
  if (a.shared_after < 0 || a.frozen_iter < 0 || a.fusion_nearest < 0) {
    error = "--shared-after, --frozen-iter and --fusion-nearest must be >= 0";
    return false;
  }
  if (!a.hyper.empty() && static_cast<int>(a.hyper.size()) != a.dim + 2) {
    error = "--hyper needs D+2 = " + std::to_string(a.dim + 2) + " values SF2,L1..LD,SN2";
    return false;
  }
  return true;
}

bool read_csv(const std::string& path, std::vector<std::vector<double>>& rows, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = path + ": cannot open (" + std::strerror(errno) + ")";
    return false;
  }
  std::string line;
  long line_no = 0;
  std::size_t width = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<double> row;
    for (const std::string& field : split(line, ',')) {
      double v = 0.0;
      std::string f = field;
      f.erase(0, f.find_first_not_of(" \t"));
      f.erase(f.find_last_not_of(" \t") + 1);
      if (!parse_double(f.c_str(), v)) {
        error = path + ":" + std::to_string(line_no) + ": non-numeric field '" + field + "'";
        return false;
      }
      if (!std::isfinite(v)) {  // strtod takes "nan" and "inf": a sample the model would refuse
        error = path + ":" + std::to_string(line_no) + ": non-finite value '" + field + "'";
        return false;
      }
      row.push_back(v);
    }
    if (width == 0) width = row.size();
    if (row.size() != width) {
      error = path + ":" + std::to_string(line_no) + ": ragged row (" + std::to_string(row.size()) +
              " fields, expected " + std::to_string(width) + ")";
      return false;
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) {
    error = path + ": no data rows";
    return false;
  }
  return true;
}

namespace {
bool split_table(const std::string& path, const std::vector<std::vector<double>>& rows,
                 const StreamArgs& a, std::vector<double>& x, std::vector<double>& y,
                 std::string& error) {
  const int width = static_cast<int>(rows[0].size());
  int needed = a.dim;
  for (int c : a.targets) needed = std::max(needed, c);
  if (width < needed) {
    error = path + ": " + std::to_string(width) + " columns, but --dim/--targets need " +
            std::to_string(needed);
    return false;
  }
  for (const auto& row : rows) {
    for (int d = 0; d < a.dim; ++d) x.push_back(row[static_cast<std::size_t>(d)]);
    for (int c : a.targets) y.push_back(row[static_cast<std::size_t>(c - 1)]);
  }
  return true;
}
}  // namespace

bool load_stream_data(const StreamArgs& a, StreamData& data, std::string& error) {
  std::vector<std::vector<double>> train, test;
  if (!read_csv(a.train, train, error) || !read_csv(a.test, test, error)) return false;
  if (!split_table(a.train, train, a, data.train_x, data.train_y, error) ||
      !split_table(a.test, test, a, data.test_x, data.test_y, error))
    return false;
  data.n_train = static_cast<int>(train.size());
  data.n_test = static_cast<int>(test.size());
  data.R = static_cast<int>(a.targets.size());
  if (!a.inducing.empty()) {
    std::vector<std::vector<double>> z;
    if (!read_csv(a.inducing, z, error)) return false;
    if (static_cast<int>(z.size()) != a.M || static_cast<int>(z[0].size()) != a.dim) {
      error = a.inducing + ": expected M = " + std::to_string(a.M) +
              " rows of D = " + std::to_string(a.dim) + " values";
      return false;
    }
    for (const auto& row : z) data.inducing.insert(data.inducing.end(), row.begin(), row.end());
  }
  if (data.n_train < a.init) {
    error = a.train + ": " + std::to_string(data.n_train) + " rows, fewer than --init " +
            std::to_string(a.init);
    return false;
  }
  return true;
}

Summary summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.p99 =
      v[std::min(n - 1, static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n))) - 1)];
  s.max = v.back();
  return s;
}

std::string json_array(const std::vector<double>& v) {
  std::string s = "[";
  char buf[64];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.10g", i ? "," : "", std::isfinite(v[i]) ? v[i] : 0.0);
    s += std::isfinite(v[i]) ? buf : (i ? ",null" : "null");
  }
  return s + "]";
}

std::string json_summary(const Summary& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "{\"median\":%.6g,\"p99\":%.6g,\"max\":%.6g}", s.median, s.p99,
                s.max);
  return buf;
}
