// SPDX-License-Identifier: BSD-3-Clause
// pde_find: identify a partial differential equation u_t = Theta(u, u_x, ...) xi from field data u(x, t)
// with PDE-FIND (docs/pde-find.md): derivatives, a library of products of monomials and spatial
// derivatives, and TrainSTRidge (strong form), or window integrals of the same library against test
// functions (weak form, --method weak: no derivative of the data is taken).
//
// Data: --data PREFIX reads the CSV format of the paper's data sets (PREFIX_x.csv, PREFIX_t.csv and
// PREFIX_u.csv, or PREFIX_u_re.csv / PREFIX_u_im.csv for a complex field; one row per grid point, one
// column per time; read strictly by ctrlkit::io::read_table). A prefix whose file name is burgers, kdv or
// schrodinger (the three sets of ../shared/reference/pdefind/) is compared with its known PDE (for
// schrodinger the potential V = x^2 / 2 joins the library). Otherwise --pde simulates (default burgers;
// --data and --pde together are refused):
//   burgers  u_t = -u u_x + 0.1 u_xx,       256 points of [-8, 8),    101 times of [0, 10], u0 = e^-(x+2)^2
//   kdv      u_t = -6 u u_x - u_xxx,        512 points of [-30, 30),  201 times of [0, 20], the paper's
//            two solitons (speeds 1 and 0.5, from x = -20 and 5)
//   ks       u_t = -u u_x - u_xx - u_xxxx,  1024 points of [0, 32 pi), 251 times of [0, 100],
//            u0 = cos(x/16) (1 + sin(x/16)) (Kassam & Trefethen)
//   nls      u_t = 0.5 i u_xx + i |u|^2 u,  512 points of [-5, 5),    501 times of [0, pi], u0 = 2 sech x
// by pseudo-spectral solvers (ETDRK4; split-step Fourier for NLS; pde/solvers.hpp).
// --noise LEVEL adds Gaussian noise of LEVEL times the field's standard deviation (seed --seed) and
// switches the strong form to PDE-FIND's local polynomial derivatives (the settings of Table 1's rows).
// TrainSTRidge runs with PDE-FIND's settings per PDE (tolerance step; on clean KdV by the strong form an
// L0 weight of 0.1, see configure(); --l0-penalty overrides it).
//
// Prints the identified equation and, where the PDE is known, each coefficient's relative error and
// their mean ± standard deviation (Table 1's form). Writes DIR/pde_find_field.csv (x, t, u; complex: re, im,
// |u|) and DIR/pde_find_residual.csv (x, t of each regression point, the residual u_t - Theta xi; weak form:
// the window centres and the residual of the window integrals), and with gnuplot their heat maps
// pde_find_field.png and pde_find_residual.png. Returns 1 if the identified PDE of known data does not
// have exactly the true terms. Options, output and exit statuses follow docs/examples.md.

#include <chrono>
#include <cmath>
#include <complex>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/identification/pde.hpp>
#include <ctrlkit/identification/pde/solvers.hpp>
#include <ctrlkit/io/read_table.hpp>

#include "common/cli.hpp"
#include "common/output.hpp"
#include "common/plot.hpp"

namespace pde = ctrlkit::identification::pde;

namespace {

using Truth = std::vector<std::pair<std::string, std::complex<double>>>;

// Heat map of a long-format CSV: column 1 x, column 2 t, column `col` the value.
// Variables: datafile, title, col (as text), outfile.
constexpr std::string_view field_script = R"gp(
set datafile separator ","
set terminal pngcairo size 1000,700 noenhanced
set output outfile
set title title
set xlabel "x"
set ylabel "t"
set autoscale fix
set palette rgb 33,13,10
plot datafile every ::1 using 1:2:(column(int(col))) with image notitle
)gp";

// The residual at the regression points on a logarithmic colour scale: an image where they fill a
// grid (strong form), squares at the window centres (weak form). Variables: datafile, title, style
// ("image" or "points"), outfile.
constexpr std::string_view residual_script = R"gp(
set datafile separator ","
set terminal pngcairo size 1000,700 noenhanced
set output outfile
set title title
set xlabel "x"
set ylabel "t"
set cblabel "|u_t - Theta xi|"
set autoscale fix
set logscale cb
set format cb "%.0e"
set palette rgb 33,13,10
if (style eq "image") {
  plot datafile every ::1 using 1:2:3 with image notitle
} else {
  set offsets graph 0.02, graph 0.02, graph 0.02, graph 0.02
  plot datafile every ::1 using 1:2:3 with points pt 5 ps 1 palette notitle
}
)gp";

// What is identified: the field, the library, the schemes, and the truth when known.
struct Problem {
  std::string name;                 // "burgers", ... or the data prefix
  std::optional<pde::FieldData> u;  // the clean field
  Eigen::VectorXd x, t;
  pde::LibrarySpec spec;
  pde::SystemOptions noisy;  // derivative schemes with --noise (clean data: finite differences)
  pde::TrainStRidge optimizer{};
  double clean_l0_penalty = -1.0;  // TrainSTRidge's L0 weight on noiseless data, strong form (< 0: default)
  Truth truth;                     // empty: unknown
};

// The settings of Table 1's rows (tests/benchmarks/pde_bench.cpp, docs/pde-find.md).
void configure(Problem& p, const std::string& kind) {
  using M = pde::DerivativeMethod;
  if (kind == "burgers") {
    p.truth = {{"u u_x", -1.0}, {"u_xx", 0.1}};
    p.noisy.space = {M::polynomial, false, 6, 12};
    p.noisy.time = {M::polynomial, false, 6, 10};
  } else if (kind == "kdv") {
    p.truth = {{"u u_x", -6.0}, {"u_xxx", -1.0}};
    // Clean data: TrainSTRidge's default L0 weight, 0.001 cond(Theta), is 10.5 on the simulation (9.8
    // on the paper's data) against a test residual |u_t| of 6.9, so the empty model can score best
    // (it does on the simulation); 0.1 leaves the choice to the residual. At 1 % noise the default
    // finds the true terms and 0.1 keeps three spurious ones.
    p.clean_l0_penalty = 0.1;
    p.noisy.space = {M::polynomial, false, 5, 20};
    p.noisy.time = {M::polynomial, false, 4, 10};
  } else if (kind == "schrodinger") {
    p.truth = {{"u_xx", {0.0, 0.5}}, {"V u", {0.0, -1.0}}};
    p.spec.derivative_order = 2;
    p.spec.known.push_back({"V", 0.5 * p.x.array().square().matrix()});
    p.noisy.space = {M::polynomial, false, 5, 20};
    p.noisy.time = {M::polynomial, false, 4, 10};
  } else if (kind == "nls") {
    p.truth = {{"u_xx", {0.0, 0.5}}, {"|u|^2 u", {0.0, 1.0}}};
    p.spec.degree = 3;
    p.noisy.space = {M::polynomial, false, 4, 10};
    p.noisy.time = {M::polynomial, false, 4, 10};
    p.optimizer.tolerance_step = 500.0;  // PDE-FIND's d_tol for NLS
  } else if (kind == "ks") {
    p.truth = {{"u u_x", -1.0}, {"u_xx", -1.0}, {"u_xxxx", -1.0}};
    p.spec.degree = 5;  // PDE-FIND: P = 5
    p.spec.derivative_order = 4;
    p.noisy.space = {M::polynomial, false, 12, 40};
    p.noisy.time = {M::polynomial, false, 3, 4};
    p.optimizer.tolerance_step = 5.0;  // PDE-FIND's d_tol for KS
  }
}

// The field of the simulation `kind` on the grid documented above.
pde::Simulation simulate(const std::string& kind) {
  if (kind == "burgers") {
    const pde::PeriodicDomain d{-8.0, 16.0, 256};
    const Eigen::VectorXd x = d.nodes();
    const Eigen::VectorXd u0 = (-(x.array() + 2.0).square()).exp();
    return pde::simulate_burgers(d, 0.1, u0, Eigen::VectorXd::LinSpaced(101, 0.0, 10.0), 0.01);
  }
  if (kind == "kdv") {
    // The paper's data: solitons (c / 2) sech^2(sqrt(c) / 2 (x - x0)) of speeds c = 1 at x0 = -20 and
    // c = 0.5 at x0 = 5 (25 apart: their sum is a two-soliton state to ~1e-9).
    const pde::PeriodicDomain d{-30.0, 60.0, 512};
    const Eigen::VectorXd x = d.nodes();
    Eigen::VectorXd u0(x.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double a = 1.0 / std::cosh(0.5 * (x(i) + 20.0));
      const double b = 1.0 / std::cosh(std::sqrt(0.5) / 2.0 * (x(i) - 5.0));
      u0(i) = 0.5 * a * a + 0.25 * b * b;
    }
    return pde::simulate_kdv(d, u0, Eigen::VectorXd::LinSpaced(201, 0.0, 20.0), 1e-3);
  }
  if (kind == "ks") {
    const pde::PeriodicDomain d{0.0, 32.0 * std::numbers::pi, 1024};
    const Eigen::VectorXd x = d.nodes();
    const Eigen::VectorXd u0 = (x.array() / 16.0).cos() * (1.0 + (x.array() / 16.0).sin());
    return pde::simulate_kuramoto_sivashinsky(d, u0, Eigen::VectorXd::LinSpaced(251, 0.0, 100.0), 0.025);
  }
  const pde::PeriodicDomain d{-5.0, 10.0, 512};  // nls: the N = 2 soliton, a breather of period pi / 2
  const Eigen::VectorXd x = d.nodes();
  Eigen::VectorXcd u0(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) u0(i) = 2.0 / std::cosh(x(i));
  return pde::simulate_nls(d, u0, Eigen::VectorXd::LinSpaced(501, 0.0, std::numbers::pi),
                           std::numbers::pi / 5000.0);
}

// `f` plus Gaussian noise of standard deviation level * std(u) on every part (for complex u the
// complex standard deviation, on the real and on the imaginary part).
pde::FieldData with_noise(const pde::FieldData& f, const Eigen::VectorXd& x, const Eigen::VectorXd& t,
                          double level, std::uint64_t seed) {
  std::vector<Eigen::MatrixXd> parts{f.real(0)};
  if (f.is_complex()) parts.push_back(f.imag(0));
  double var = 0.0;
  for (const Eigen::MatrixXd& p : parts) var += (p.array() - p.mean()).square().mean();
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal;
  for (Eigen::MatrixXd& p : parts)
    for (Eigen::Index k = 0; k < p.size(); ++k) p.data()[k] += level * std::sqrt(var) * normal(gen);
  if (f.is_complex()) return pde::FieldData::complex(x, t, {parts[0]}, {parts[1]});
  return pde::FieldData(x, t, {parts[0]});
}

Eigen::VectorXd read_column(const std::string& path) {
  const Eigen::MatrixXd m = ctrlkit::io::read_table(path).values;  // a bad file: exit 2 (guarded_main)
  if (m.cols() != 1)
    throw example::UsageError(fmt::format("'{}': expected one value a line, got {} columns", path, m.cols()));
  return m.col(0);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

int run(int argc, char** argv) {
  std::string data, kind, method = "strong";  // kind empty: burgers, unless --data
  double noise = 0.0;
  std::uint64_t seed = 1;
  std::optional<double> l0_penalty;
  example::App app(
      "pde_find",
      "Identify a PDE u_t = Theta xi from field data (--data PREFIX, the PDE-FIND CSV format) or "
      "from a simulation (--pde) with PDE-FIND: derivatives or weak-form windows, a library, "
      "TrainSTRidge.");
  app.text("--data", "PREFIX", data,
           "PREFIX_x.csv, PREFIX_t.csv, PREFIX_u.csv (or PREFIX_u_re.csv, PREFIX_u_im.csv); none: --pde")
      .text("--pde", "NAME", kind, "the PDE simulated (not with --data; none: burgers)",
            {"burgers", "kdv", "ks", "nls"})
      .number("--noise", noise, "Gaussian noise, X times the field's standard deviation",
              example::Range::between(0, 10))
      .integer<std::uint64_t>("--seed", seed, "noise seed")
      .text("--method", "FORM", method, "strong (derivatives of the data) or weak (window integrals)",
            {"strong", "weak"})
      .number("--l0-penalty", l0_penalty,
              "TrainSTRidge's weight of the number of terms (< 0: 0.001 cond(Theta); unset: 0.1 on clean KdV "
              "by the strong form, else 0.001 cond(Theta))");
  if (const auto code = app.parse(argc, argv)) return *code;
  if (!data.empty() && !kind.empty())
    throw example::UsageError(
        fmt::format("--data and --pde: expected one of them, got both ('{}', '{}')", data, kind));
  if (kind.empty()) kind = "burgers";
  const example::OutputDir out(app.out_dir());
  std::ostream& log = app.log();

  auto t0 = std::chrono::steady_clock::now();
  Problem p;
  if (!data.empty()) {
    p.name = data;
    p.x = read_column(data + "_x.csv");
    p.t = read_column(data + "_t.csv");
    const bool complex_field =
        !std::filesystem::exists(data + "_u.csv") && std::filesystem::exists(data + "_u_re.csv");
    if (complex_field) {
      p.u = pde::FieldData::complex(p.x, p.t, {ctrlkit::io::read_table(data + "_u_re.csv").values},
                                    {ctrlkit::io::read_table(data + "_u_im.csv").values});
    } else {
      p.u = pde::FieldData(p.x, p.t, {ctrlkit::io::read_table(data + "_u.csv").values});
    }
    const std::string stem = std::filesystem::path(data).filename().string();
    if ((stem == "burgers" || stem == "kdv") && !complex_field) configure(p, stem);
    if (stem == "schrodinger" && complex_field) configure(p, stem);
  } else {
    p.name = kind;
    pde::Simulation sim = simulate(kind);
    if (sim.status != ctrlkit::Status::success) {
      std::cerr << fmt::format("pde_find: simulating {} failed at t = {}: {}\n", kind, sim.reached,
                               ctrlkit::to_string(sim.status));
      return example::exit_check_failed;
    }
    p.u = std::move(*sim.field);
    p.x = Eigen::VectorXd::LinSpaced(p.u->x().size, p.u->x()[0], p.u->x()[p.u->x().size - 1]);
    p.t = Eigen::VectorXd::LinSpaced(p.u->t().size, p.u->t()[0], p.u->t()[p.u->t().size - 1]);
    configure(p, kind);
  }
  const double data_ms = ms_since(t0);
  const bool weak = method == "weak";
  if (noise == 0.0 && !weak) p.optimizer.l0_penalty = p.clean_l0_penalty;
  if (l0_penalty) p.optimizer.l0_penalty = *l0_penalty;
  const pde::FieldData u = noise > 0.0 ? with_noise(*p.u, p.x, p.t, noise, seed) : *p.u;

  t0 = std::chrono::steady_clock::now();
  const pde::LinearSystem s =
      weak ? pde::build_weak_system(u, p.spec)
           : pde::build_linear_system(u, p.spec, noise > 0.0 ? p.noisy : pde::SystemOptions{});
  const double system_ms = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  const pde::PdeModel m = pde::identify(s, p.optimizer);
  const double fit_ms = ms_since(t0);

  // The residual u_t - Theta xi at each point (complex: its modulus; rows N..2N-1 are the imaginary parts).
  Eigen::VectorXd xi(s.theta.cols());
  xi.head(m.coefficients.rows()) = m.coefficients.col(0).real();
  if (s.is_complex) xi.tail(m.coefficients.rows()) = m.coefficients.col(0).imag();
  const Eigen::VectorXd r = s.rhs.col(0) - s.theta * xi;
  const Eigen::Index n = s.points();
  Eigen::VectorXd residual = r.head(n).cwiseAbs();
  if (s.is_complex) residual = (r.head(n).array().square() + r.tail(n).array().square()).sqrt();
  const double relative_residual = r.norm() / s.rhs.col(0).norm();

  // Errors against the known PDE, and the check: exactly the true terms.
  const bool known = !p.truth.empty();
  std::vector<double> errors;
  double mean_error = 0.0, std_error = 0.0;  // Table 1's figure: mean ± std over the true coefficients
  bool terms_ok = true;
  if (known) {
    errors = pde::relative_errors(m, p.truth);
    for (double e : errors) mean_error += e / double(errors.size());
    for (double e : errors) std_error += (e - mean_error) * (e - mean_error) / double(errors.size() - 1);
    std_error = std::sqrt(std_error);
    terms_ok = m.active_terms() == int(p.truth.size());
    for (const auto& term : p.truth) terms_ok = terms_ok && m.coefficient(term.first) != 0.0;
  }

  // CSV: the field on the grid (plotted as a heat map), the residual at the points.
  const bool cplx = u.is_complex();
  example::Csv field(cplx ? std::vector<std::string>{"x", "t", "re_u", "im_u", "abs_u"}
                          : std::vector<std::string>{"x", "t", "u"});
  for (Eigen::Index j = 0; j < p.t.size(); ++j)
    for (Eigen::Index i = 0; i < p.x.size(); ++i) {
      if (cplx) {
        const double re = u.real(0)(i, j), im = u.imag(0)(i, j);
        field.row({p.x(i), p.t(j), re, im, std::hypot(re, im)});
      } else {
        field.row({p.x(i), p.t(j), u.real(0)(i, j)});
      }
    }
  example::Csv res({"x", "t", "residual"});
  for (Eigen::Index k = 0; k < n; ++k)
    res.row({p.x(s.x_index[std::size_t(k)]), p.t(s.t_index[std::size_t(k)]), residual(k)});
  const auto field_csv = field.save(out, "pde_find_field.csv", log);
  const auto residual_csv = res.save(out, "pde_find_residual.csv", log);
  bool ok = true;
  if (app.plot()) {
    const std::string eq = m.equation(0, 4);
    ok = example::plot(out, field_script,
                       {{"datafile", field_csv.string()},
                        {"col", cplx ? "5" : "3"},
                        {"title", fmt::format("{}: {} (x, t)", p.name, cplx ? "|u|" : "u")}},
                       "pde_find_field.png", log) != example::PlotOutcome::failed;
    ok = example::plot(out, residual_script,
                       {{"datafile", residual_csv.string()},
                        {"style", weak ? "points" : "image"},
                        {"title", fmt::format("|u_t - Theta xi| ({} form{}): {}", method,
                                              weak ? ", window centres" : "", eq)}},
                       "pde_find_residual.png", log) != example::PlotOutcome::failed &&
         ok;
  }

  if (app.json()) {
    example::JsonValue terms = example::JsonValue::array();
    for (Eigen::Index j = 0; j < m.coefficients.rows(); ++j) {
      const std::complex<double> z = m.coefficients(j, 0);
      if (z == 0.0) continue;
      example::JsonValue term = {{"term", m.terms[std::size_t(j)].name}, {"re", z.real()}};
      if (cplx) term.set("im", z.imag());
      terms.push_back(term);
    }
    example::JsonValue result = {{"program", "pde_find"},
                                 {"data", p.name},
                                 {"grid", {p.x.size(), p.t.size()}},
                                 {"noise", noise},
                                 {"seed", seed},
                                 {"method", method},
                                 {"points", n},
                                 {"library_terms", s.features()},
                                 {"equation", m.equation(0, 4)},
                                 {"terms", terms},
                                 {"status", std::string(ctrlkit::to_string(m.status))},
                                 {"relative_residual", relative_residual}};
    if (known) {
      example::JsonValue err = example::JsonValue::array();
      for (std::size_t k = 0; k < errors.size(); ++k)
        err.push_back({{"term", p.truth[k].first}, {"relative_error", errors[k]}});
      result.set("errors", err);
      result.set("mean_relative_error", mean_error);
      result.set("std_relative_error", std_error);
      result.set("terms_correct", terms_ok);
    }
    result.set("timings_ms", {{"data", data_ms}, {"system", system_ms}, {"fit", fit_ms}});
    example::print_json(result);
  } else {
    fmt::print("PDE-FIND ({} form) on {} ({} x {} grid{}), {} points, {} library terms:\n  {}\n", method,
               p.name, p.x.size(), p.t.size(), noise > 0.0 ? fmt::format(", noise {} std", noise) : "", n,
               s.features(), m.equation(0, 4));
    if (known) {
      fmt::print("coefficient errors against the known PDE (relative):\n");
      for (std::size_t k = 0; k < errors.size(); ++k) {
        const std::complex<double> z = m.coefficient(p.truth[k].first), w = p.truth[k].second;
        fmt::print("  {:<8} true {:>16}  found {:>16}  error {:.3f} %\n", p.truth[k].first,
                   cplx ? fmt::format("{:.4f}{:+.4f}i", w.real(), w.imag()) : fmt::format("{:.4f}", w.real()),
                   cplx ? fmt::format("{:.4f}{:+.4f}i", z.real(), z.imag()) : fmt::format("{:.4f}", z.real()),
                   100.0 * errors[k]);
      }
      fmt::print("error {:.3g} ± {:.2g} % (Table 1's form: mean ± std); terms {}\n", 100.0 * mean_error,
                 100.0 * std_error, terms_ok ? "correct" : "WRONG");
    }
    fmt::print("relative residual |u_t - Theta xi| / |u_t| = {:.3e}\n", relative_residual);
    fmt::print("timings: data {:.1f} ms, {} {:.1f} ms, TrainSTRidge {:.1f} ms; status {}\n", data_ms,
               weak ? "weak system" : "derivatives + library", system_ms, fit_ms,
               ctrlkit::to_string(m.status));
  }
  if (!terms_ok) {
    std::cerr << "pde_find: sanity check failed: the identified PDE does not have the true terms\n";
    return example::exit_check_failed;
  }
  return ok ? example::exit_ok : example::exit_check_failed;
}

}  // namespace

int main(int argc, char** argv) {
  return example::guarded_main("pde_find", [&] { return run(argc, argv); });
}
