// SPDX-License-Identifier: BSD-3-Clause
// The identify_* driver (identify_common.hpp), compiled once into a library that both programs link,
// so that neither compiles subspace identification, the table reader and the toolkit again.

#include <chrono>
#include <complex>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/identification/subspace/identify.hpp>
#include <ctrlkit/io/read_table.hpp>
#include <ctrlkit/lti/detail/eigenvalues.hpp>
#include <ctrlkit/lti/state_space.hpp>

#include "common/cli.hpp"
#include "common/output.hpp"
#include "common/plot.hpp"
#include "identification/identify_common.hpp"

namespace example::identify {

namespace id = ctrlkit::identification::subspace;
namespace lti = ctrlkit::lti;

namespace {

// Measured against simulated output, one panel per output, against time; the fit in each legend.
// Variables: datafile, outputs, fits (one word per output), t0 and tshown (the time range shown), title.
constexpr std::string_view output_script = R"gp(
outputs = outputs + 0
tshown = tshown + 0
t0 = t0 + 0
set terminal pngcairo size 1000,(outputs > 1 ? 330 * outputs : 420) font ",11" noenhanced
set output outfile
set datafile separator ","
set multiplot layout outputs,1 title title
set grid
set key below horizontal
set xrange [t0:t0 + tshown]
set xlabel "t [s]"
do for [i=1:outputs] {
  set ylabel sprintf("y%d", i)
  plot datafile using 1:(column(1+i)) skip 1 with lines lw 2.5 lc rgb "black" title "measured", \
       datafile using 1:(column(1+outputs+i)) skip 1 with lines lw 1.5 lc rgb "#d62728" \
         title sprintf("simulated (fit %s %%)", word(fits, i))
}
unset multiplot
)gp";

// The singular values behind the order choice, the chosen order marked. Variables: datafile, order.
constexpr std::string_view singular_values_script = R"gp(
order = order + 0
set terminal pngcairo size 700,450 font ",11" noenhanced
set output outfile
set datafile separator ","
set title sprintf("singular values of W1 O W2 (order n = %d)", order)
set logscale y
set grid
set xlabel "index i"
set ylabel "sigma_i"
set arrow 1 from first order + 0.5, graph 0 to first order + 0.5, graph 1 nohead dt 2 lc rgb "#d62728"
plot datafile using 1:2 skip 1 with linespoints pt 7 lw 2 title "sigma_i"
)gp";

/// The rows of `m` as a JSON array of arrays.
inline JsonValue rows_json(const Eigen::MatrixXd& m) {
  JsonValue a = JsonValue::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) a.push_back(json_array(m.row(i)));
  return a;
}

inline std::string matrix_text(std::string_view name, const Eigen::MatrixXd& m) {
  std::string s = fmt::format("{} =\n", name);
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += "   ";
    for (Eigen::Index j = 0; j < m.cols(); ++j) s += fmt::format(" {:>11.5g}", m(i, j));
    s += "\n";
  }
  return s;
}

}  // namespace

int run(int argc, char** argv, const Case& c) {
  std::string data, validation, method = c.method;
  bool header = false;
  Eigen::Index inputs = c.inputs, order = c.order, block_rows = c.block_rows, plot_samples = c.plot_samples;
  std::optional<Eigen::Index> outputs = c.outputs;
  double ts = c.ts;
  App app(c.program, c.summary);
  app.text("--data", "FILE", data, c.data_help)
      .text("--validation", "FILE", validation,
            "validation record with the same columns (default: the second half of --data)")
      .flag("--header", header, "the first line of --data and --validation names the columns")
      .integer("--inputs", inputs, "the first N columns are inputs", Eigen::Index{1}, Eigen::Index{64})
      .integer("--outputs", outputs, "the next N columns are outputs (default: every remaining column)",
               Eigen::Index{1}, Eigen::Index{64})
      .integer("--order", order, "model order n (0: from the largest gap of the singular values)",
               Eigen::Index{0}, Eigen::Index{200})
      .integer("--block-rows", block_rows, "past and future horizon s (block rows of the Hankel matrices)",
               Eigen::Index{1}, Eigen::Index{200})
      .text("--method", "NAME", method,
            "subspace weighting: n4sid (unweighted N4SID), moesp (PO-MOESP; what SLICOT's and Octave's n4sid "
            "compute) or cva",
            {"n4sid", "moesp", "cva"})
      .number("--ts", ts, "sampling time [s] (the time axis of the CSV and the plot)", Range::positive())
      .integer("--plot-samples", plot_samples, "validation samples shown in the plot (0: all)",
               Eigen::Index{0}, Eigen::Index{1000000000});
  if (const auto code = app.parse(argc, argv)) return *code;
  std::ostream& log = app.log();

  // The records: --data, else the default (a file of the data folder, or computed).
  const bool default_data = data.empty();
  Records rec;
  std::string source;
  Eigen::Index first_validation_sample = 0;  // index of the validation record's first sample in --data
  const ctrlkit::io::TableOptions table_options{.header = header};
  if (default_data && c.generate) {
    rec = c.generate();
    source = "generated (see --help)";
    if (!validation.empty()) rec.validation = ctrlkit::io::read_table(validation, table_options).values;
  } else {
    if (default_data) {
      const std::filesystem::path folder = data_folder(), file = folder / c.data_file;
      std::error_code ec;
      if (folder.empty() || !std::filesystem::is_regular_file(file, ec)) {
        log << c.program << ": skipped: the record " << c.data_file << " is not in the data folder"
            << (folder.empty() ? std::string(" (none configured)") : " '" + folder.string() + "'")
            << "; set CTRLKIT_DATA_DIR to the folder that holds it, or pass --data FILE\n";
        return exit_skipped;
      }
      data = file.string();
    }
    source = data;
    const Eigen::MatrixXd table = ctrlkit::io::read_table(data, table_options).values;
    if (validation.empty()) {
      const Eigen::Index half = table.rows() / 2;
      rec.estimation = table.topRows(half);
      first_validation_sample = half;
      rec.validation = table.bottomRows(table.rows() - half);
    } else {
      rec.estimation = table;
      rec.validation = ctrlkit::io::read_table(validation, table_options).values;
    }
  }
  const Eigen::Index columns = rec.estimation.cols();
  const Eigen::Index p = outputs.value_or(columns - inputs);
  if (p < 1 || inputs + p > columns)
    throw UsageError(fmt::format("the record has {} columns: it cannot hold {} inputs and {} outputs",
                                 columns, inputs,
                                 outputs ? fmt::format("{}", p) : std::string("at least 1")));
  if (rec.validation.cols() < inputs + p)
    throw UsageError(
        fmt::format("the validation record has {} columns, {} needed", rec.validation.cols(), inputs + p));
  const OutputDir out(app.out_dir());

  Eigen::MatrixXd est = rec.estimation.leftCols(inputs + p), val = rec.validation.leftCols(inputs + p);
  if (c.demean) {
    est.rowwise() -= est.colwise().mean();
    val.rowwise() -= val.colwise().mean();
  }
  id::SubspaceOptions o;
  o.method = method == "n4sid" ? id::SubspaceMethod::n4sid
             : method == "cva" ? id::SubspaceMethod::cva
                               : id::SubspaceMethod::moesp;
  o.order = order;
  o.block_rows = block_rows;
  o.sample_time = ts;
  const auto t0 = std::chrono::steady_clock::now();
  const id::SubspaceResult r = id::identify_subspace(est.leftCols(inputs), est.rightCols(p), o);
  const auto t1 = std::chrono::steady_clock::now();
  const Eigen::MatrixXd uv = val.leftCols(inputs), yv = val.rightCols(p);
  const Eigen::VectorXd x0 =
      c.validation_x0 ? id::estimate_initial_state(r.model, uv, yv) : Eigen::VectorXd::Zero(r.model.states());
  const Eigen::MatrixXd yhat = lti::simulate(r.model, uv, x0);
  const Eigen::VectorXd fit = lti::fit_percent(yv, yhat);
  const bool has_k = r.noise_status == ctrlkit::Status::success;
  const Eigen::VectorXd fit_pred =
      has_k ? lti::fit_percent(yv, lti::predict(r.model, uv, yv, x0)) : Eigen::VectorXd();
  const auto t2 = std::chrono::steady_clock::now();
  const double ms_id = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double ms_val = std::chrono::duration<double, std::milli>(t2 - t1).count();

  std::vector<std::string> names{"t"};
  for (Eigen::Index i = 0; i < p; ++i) names.push_back(fmt::format("y{}", i + 1));
  for (Eigen::Index i = 0; i < p; ++i) names.push_back(fmt::format("yhat{}", i + 1));
  Csv output(names);
  std::vector<double> row(names.size());
  for (Eigen::Index k = 0; k < yv.rows(); ++k) {
    row[0] = static_cast<double>(first_validation_sample + k) * ts;
    for (Eigen::Index i = 0; i < p; ++i) {
      row[static_cast<std::size_t>(1 + i)] = yv(k, i);
      row[static_cast<std::size_t>(1 + p + i)] = yhat(k, i);
    }
    output.row(row);
  }
  Csv sigma({"i", "sigma"});
  for (Eigen::Index i = 0; i < r.singular_values.size(); ++i)
    sigma.row({static_cast<double>(i + 1), r.singular_values(i)});
  const auto output_csv = output.save(out, c.name + "_output.csv", log);
  const auto sigma_csv = sigma.save(out, c.name + "_singular_values.csv", log);

  bool ok = true;
  if (app.plot()) {
    const Eigen::Index shown = plot_samples == 0 ? yv.rows() : std::min(plot_samples, yv.rows());
    std::string fits;
    for (Eigen::Index i = 0; i < p; ++i) fits += fmt::format("{}{:.1f}", i ? " " : "", fit(i));
    const std::string title = fmt::format(
        "{}: n = {} ({}, s = {}), validation on {} samples{}", c.name, r.order, method, block_rows, yv.rows(),
        shown < yv.rows() ? fmt::format(" (the first {} shown)", shown) : std::string());
    ok &= plot(out, output_script,
               {{"datafile", output_csv.string()},
                {"outputs", fmt::format("{}", p)},
                {"fits", fits},
                {"t0", fmt::format("{}", static_cast<double>(first_validation_sample) * ts)},
                {"tshown", fmt::format("{}", static_cast<double>(std::max<Eigen::Index>(shown - 1, 1)) * ts)},
                {"title", title}},
               c.name + "_output.png", log) != PlotOutcome::failed;
    ok &= plot(out, singular_values_script,
               {{"datafile", sigma_csv.string()}, {"order", fmt::format("{}", r.order)}},
               c.name + "_singular_values.png", log) != PlotOutcome::failed;
  }
  // The sanity check holds for the default records only (their figures are the documented ones).
  const bool checked = default_data && validation.empty();
  const bool fit_ok = !checked || fit.minCoeff() >= c.min_fit;
  ok &= fit_ok;

  const Eigen::VectorXcd eig = ctrlkit::lti::detail::eigenvalues(r.model.A).values;
  if (app.json()) {
    JsonValue eigen_json = JsonValue::array();
    for (const std::complex<double>& z : eig) eigen_json.push_back({{"re", z.real()}, {"im", z.imag()}});
    print_json({{"program", c.program},
                {"data", source},
                {"estimation_samples", est.rows()},
                {"validation_samples", val.rows()},
                {"inputs", inputs},
                {"outputs", p},
                {"method", method},
                {"order", r.order},
                {"order_automatic", r.order_automatic},
                {"order_clear_cut", r.order_clear_cut},
                {"order_reason", r.order_reason},
                {"block_rows", block_rows},
                {"ts", ts},
                {"A", rows_json(r.model.A)},
                {"B", rows_json(r.model.B)},
                {"C", rows_json(r.model.C)},
                {"D", rows_json(r.model.D)},
                {"K", rows_json(r.model.K)},
                {"eigenvalues", eigen_json},
                {"singular_values", json_array(r.singular_values)},
                {"fit_percent", json_array(fit)},
                {"prediction_fit_percent", has_k ? json_array(fit_pred) : JsonValue()},
                {"min_fit_percent", checked ? JsonValue(c.min_fit) : JsonValue()},
                {"used_qr", r.used_qr},
                {"timing_ms", {{"identify", ms_id}, {"validate", ms_val}}},
                {"ok", ok}});
  } else {
    std::string eig_text;
    for (const std::complex<double>& z : eig)
      eig_text += z.imag() == 0 ? fmt::format("  {:.5g}", z.real())
                                : fmt::format("  {:.5g}{:+.5g}i", z.real(), z.imag());
    std::string fit_text;
    for (Eigen::Index i = 0; i < p; ++i) fit_text += fmt::format("  y{} {:.2f}", i + 1, fit(i));
    std::string pred_text;
    for (Eigen::Index i = 0; i < fit_pred.size(); ++i)
      pred_text += fmt::format("  y{} {:.2f}", i + 1, fit_pred(i));
    std::string sv_text;
    for (Eigen::Index i = 0; i < r.singular_values.size(); ++i)
      sv_text += fmt::format(" {:.4g}", r.singular_values(i));
    std::cout << fmt::format("data: {} ({} estimation and {} validation samples; inputs {}, outputs {})\n",
                             source, est.rows(), val.rows(), inputs, p)
              << fmt::format("{}: order n = {}{}, s = {}, {} factor\n", method, r.order,
                             r.order_automatic ? " (automatic)" : "", block_rows,
                             r.used_qr ? "QR" : "Cholesky")
              << "order: " << r.order_reason
              << (r.order_automatic && !r.order_clear_cut ? " -- WARNING: look at the singular values" : "")
              << "\n"
              << "singular values:" << sv_text << "\n"
              << matrix_text("A", r.model.A) << matrix_text("B", r.model.B) << matrix_text("C", r.model.C)
              << matrix_text("D", r.model.D) << "eigenvalues of A:" << eig_text << "\n"
              << "validation fit [%]:" << fit_text
              << (checked ? fmt::format(" (check: each >= {} %)", c.min_fit) : std::string()) << "\n"
              << "one-step prediction fit [%]:" << (has_k ? pred_text : std::string("  (no noise model)"))
              << "\n"
              << fmt::format("time: identify {:.3g} ms, validate {:.3g} ms\n", ms_id, ms_val);
  }
  if (!fit_ok)
    std::cerr << fmt::format("{}: CHECK FAILED: a validation fit ({:.2f} %) is below {} %\n", c.program,
                             fit.minCoeff(), c.min_fit);
  return ok ? exit_ok : exit_check_failed;
}

}  // namespace example::identify
