// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Shared driver of the identify_* examples: option parsing, identification, printing, CSV/PNG output.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include <ctrlkit/identification/subspace.hpp>
#include <ctrlkit/lti.hpp>

#include "common/example_support.hpp"

namespace example {

namespace id = ctrlkit::identification;
namespace lti = ctrlkit::lti;

struct Settings {
  std::string name;        // output file prefix
  std::string data;        // estimation record
  std::string validation;  // optional validation record ("" = split the estimation record in halves)
  Eigen::Index inputs = 1;
  Eigen::Index outputs = -1;  // -1 = all remaining columns
  Eigen::Index order = 4;
  Eigen::Index block_rows = 10;
  id::SubspaceMethod method = id::SubspaceMethod::moesp;
  bool json = false;
  bool plot = true;
  bool demean = true;
  bool validation_x0 = true;  // estimate x0 on the validation record
  std::string out_dir = ".";
  double min_fit = -1e300;  // sanity check on the validation fits (default data only)
  bool user_data = false;   // --data given: a missing file is an error, not a skip
};

inline void usage(const char* prog, const Settings& s) {
  std::printf(
      "usage: %s [--data FILE --inputs K [--outputs P] [--validation FILE]] [--order N] [--block-rows S]\n"
      "          [--method n4sid|moesp|cva] [--json] [--no-plot] [--out DIR] [--help]\n"
      "Identifies a discrete-time state-space model by subspace identification.\n"
      "  --data FILE      record, one sample per line, whitespace- or comma-separated; the first K columns\n"
      "                   are inputs, the next P (default: all remaining) outputs. Default: %s\n"
      "  --validation F   validation record (default: the second half of the data; means are removed)\n"
      "  --order N        model order (0 = automatic, largest singular-value gap); default %ld\n"
      "  --block-rows S   past/future horizon s; default %ld\n"
      "  --json           print model, singular values, fits and timings as one JSON object\n"
      "  --no-plot        do not render PNGs (they need gnuplot)\n"
      "  --out DIR        where CSV and PNG files go; default .\n",
      prog, s.data.c_str(), long(s.order), long(s.block_rows));
}

// Returns 0 to continue, 1 for --help (exit 0), 2 for an error (exit 2).
inline int parse(int argc, char** argv, Settings& s) {
  bool user_data = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::optional<std::string> {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s: option %s needs a value (%s); try --help\n", argv[0], a.c_str(), what);
        return std::nullopt;
      }
      return std::string(argv[++i]);
    };
    auto integer = [&](const char* what, Eigen::Index& out) {
      const auto v = value(what);
      if (!v) return false;
      char* end = nullptr;
      const long x = std::strtol(v->c_str(), &end, 10);
      if (end == v->c_str() || *end != '\0' || x < 0) {
        std::fprintf(stderr, "%s: %s expects a non-negative integer, got '%s'\n", argv[0], a.c_str(),
                     v->c_str());
        return false;
      }
      out = x;
      return true;
    };
    if (a == "--help" || a == "-h") {
      usage(argv[0], s);
      return 1;
    } else if (a == "--data") {
      const auto v = value("file");
      if (!v) return 2;
      s.data = *v;
      user_data = true;
      s.user_data = true;
    } else if (a == "--validation") {
      const auto v = value("file");
      if (!v) return 2;
      s.validation = *v;
    } else if (a == "--inputs") {
      if (!integer("count", s.inputs)) return 2;
    } else if (a == "--outputs") {
      if (!integer("count", s.outputs)) return 2;
    } else if (a == "--order") {
      if (!integer("n", s.order)) return 2;
    } else if (a == "--block-rows") {
      if (!integer("s", s.block_rows)) return 2;
    } else if (a == "--method") {
      const auto v = value("n4sid|moesp|cva");
      if (!v) return 2;
      if (*v == "n4sid")
        s.method = id::SubspaceMethod::n4sid;
      else if (*v == "moesp")
        s.method = id::SubspaceMethod::moesp;
      else if (*v == "cva")
        s.method = id::SubspaceMethod::cva;
      else {
        std::fprintf(stderr, "%s: unknown method '%s' (expected n4sid, moesp or cva)\n", argv[0], v->c_str());
        return 2;
      }
    } else if (a == "--json") {
      s.json = true;
    } else if (a == "--no-plot") {
      s.plot = false;
    } else if (a == "--out") {
      const auto v = value("directory");
      if (!v) return 2;
      s.out_dir = *v;
    } else {
      std::fprintf(stderr, "%s: unknown option '%s'; try --help\n", argv[0], a.c_str());
      return 2;
    }
  }
  if (user_data) s.min_fit = -1e300;  // the sanity check applies to the default data only
  return 0;
}

inline std::string json_matrix(const Eigen::MatrixXd& m) {
  std::ostringstream os;
  os.precision(17);
  os << "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    os << (i ? "," : "") << "[";
    for (Eigen::Index j = 0; j < m.cols(); ++j) os << (j ? "," : "") << m(i, j);
    os << "]";
  }
  return os.str() + "]";
}

inline bool file_exists(const std::string& path) {
  std::ifstream f(path);
  return f.good();
}

inline int run(int argc, char** argv, Settings s) {
  const int parsed = parse(argc, argv, s);
  if (parsed == 1) return 0;
  if (parsed == 2) return 2;
  if (!file_exists(s.data) && s.user_data) {
    std::fprintf(stderr, "%s: cannot read '%s'\n", argv[0], s.data.c_str());
    return 2;
  }
  if (!file_exists(s.data)) {
    std::printf("skipped: data not found (%s); pass --data FILE or configure CTRLKIT_DATA_DIR\n",
                s.data.c_str());
    return 0;
  }
  try {
    const Eigen::MatrixXd table = id::read_table(s.data);
    const Eigen::Index p = s.outputs < 0 ? table.cols() - s.inputs : s.outputs;
    if (s.inputs < 1 || p < 1 || s.inputs + p > table.cols()) {
      std::fprintf(stderr, "%s: '%s' has %ld columns; cannot take %ld inputs and %ld outputs\n", argv[0],
                   s.data.c_str(), long(table.cols()), long(s.inputs), long(p));
      return 2;
    }
    Eigen::MatrixXd est, val;
    if (s.validation.empty()) {
      const Eigen::Index h = table.rows() / 2;
      est = table.topRows(h).leftCols(s.inputs + p);
      val = table.bottomRows(table.rows() - h).leftCols(s.inputs + p);
    } else {
      est = table.leftCols(s.inputs + p);
      const Eigen::MatrixXd vt = id::read_table(s.validation);
      if (vt.cols() < s.inputs + p) {
        std::fprintf(stderr, "%s: validation record has too few columns\n", argv[0]);
        return 2;
      }
      val = vt.leftCols(s.inputs + p);
    }
    if (s.demean) {
      est.rowwise() -= est.colwise().mean();
      val.rowwise() -= val.colwise().mean();
    }
    id::SubspaceOptions o;
    o.method = s.method;
    o.order = s.order;
    o.block_rows = s.block_rows;
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = id::identify_subspace(est.leftCols(s.inputs), est.rightCols(p), o);
    const auto t1 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd uv = val.leftCols(s.inputs), yv = val.rightCols(p);
    const Eigen::VectorXd x0 = s.validation_x0 ? id::estimate_initial_state(r.model, uv, yv)
                                               : Eigen::VectorXd::Zero(r.model.states());
    const Eigen::MatrixXd yhat = lti::simulate(r.model, uv, x0);
    const Eigen::VectorXd fit = lti::fit_percent(yv, yhat);
    const auto t2 = std::chrono::steady_clock::now();
    const double ms_id = std::chrono::duration<double, std::milli>(t1 - t0).count();
    const double ms_val = std::chrono::duration<double, std::milli>(t2 - t1).count();

    // CSV files
    const std::string prefix = s.out_dir + "/" + s.name;
    {
      std::ofstream f(prefix + "_output.csv");
      f << "k";
      for (Eigen::Index i = 0; i < p; ++i) f << ",y" << i + 1;
      for (Eigen::Index i = 0; i < p; ++i) f << ",yhat" << i + 1;
      f << "\n";
      f.precision(10);
      for (Eigen::Index k = 0; k < yv.rows(); ++k) {
        f << k;
        for (Eigen::Index i = 0; i < p; ++i) f << "," << yv(k, i);
        for (Eigen::Index i = 0; i < p; ++i) f << "," << yhat(k, i);
        f << "\n";
      }
      std::ofstream g(prefix + "_singular_values.csv");
      g << "i,sigma\n";
      g.precision(17);
      for (Eigen::Index i = 0; i < r.singular_values.size(); ++i)
        g << i + 1 << "," << r.singular_values(i) << "\n";
    }
    std::string plot_note;
    if (s.plot) {
      std::ostringstream log;
      example::render(
          std::filesystem::path(CTRLKIT_SOURCE_DIR) / "examples/identification/plot_identification.gp",
          {{"prefix", prefix}, {"outputs", std::to_string(p)}}, prefix + "_output.png", log);
      plot_note = log.str();  // one line ending in a newline; kept off stdout under --json
    }
    if (s.json) {
      std::ostringstream os;
      os.precision(17);
      os << "{\"data\":\"" << s.data << "\",\"samples\":" << est.rows() << ",\"order\":" << r.order
         << ",\"block_rows\":" << s.block_rows << ",\"A\":" << json_matrix(r.model.A)
         << ",\"B\":" << json_matrix(r.model.B) << ",\"C\":" << json_matrix(r.model.C)
         << ",\"D\":" << json_matrix(r.model.D) << ",\"K\":" << json_matrix(r.model.K)
         << ",\"singular_values\":" << json_matrix(r.singular_values.transpose())
         << ",\"fit_percent\":" << json_matrix(fit.transpose())
         << ",\"used_qr\":" << (r.used_qr ? "true" : "false") << ",\"timing_ms\":{\"identify\":" << ms_id
         << ",\"validate\":" << ms_val << "}}";
      std::cout << os.str() << "\n";
    } else {
      const Eigen::IOFormat fmt(6, 0, " ", "\n", "    ");
      std::cout << "data: " << s.data << " (" << est.rows() << " estimation, " << val.rows()
                << " validation samples)\n"
                << "order n = " << r.order << (r.order_automatic ? " (automatic)" : "")
                << ", s = " << s.block_rows << (r.used_qr ? ", QR factor" : ", Cholesky factor") << "\n"
                << "singular values: " << r.singular_values.transpose().format(Eigen::IOFormat(4)) << "\n"
                << "A =\n"
                << r.model.A.format(fmt) << "\nB =\n"
                << r.model.B.format(fmt) << "\nC =\n"
                << r.model.C.format(fmt) << "\nD =\n"
                << r.model.D.format(fmt) << "\n"
                << "eigenvalues of A: " << r.model.A.eigenvalues().transpose() << "\n"
                << "validation fit [%]: " << fit.transpose() << "\n"
                << "time: identify " << ms_id << " ms, validate " << ms_val << " ms\n"
                << "CSV: " << prefix << "_output.csv, " << prefix << "_singular_values.csv\n";
      std::cout << plot_note;
    }
    if (fit.minCoeff() < s.min_fit) {
      std::fprintf(stderr, "sanity check failed: fit %.3f %% below %.3f %%\n", fit.minCoeff(), s.min_fit);
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 2;
  }
  return 0;
}

}  // namespace example
