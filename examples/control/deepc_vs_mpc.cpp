// SPDX-License-Identifier: BSD-3-Clause
//
// deepc_vs_mpc: data-enabled predictive control (DeePC; Coulson, Lygeros, Dörfler, ECC 2019) against
// model-based predictive control, on a 2-input, 2-output, 4-state LTI plant (eigenvalues 0.9 ± 0.2i,
// 0.7, 0.5) tracking r = (1, -0.5) with |u_i| <= 0.6, Q = I, R = 0.1 I, T_ini = 4, N = 15.
//
// 1. Equivalence (the slides' "equivalent to MPC if the system is deterministic LTI"): with noise-free
//    data, the DeePC closed loop and the closed loop of a predictive controller on the true (A, B, C, D)
//    apply the same inputs and produce the same outputs, to rounding (checked: <= 1e-6).
// 2. Noise: one experiment of 200 samples with output noise σ per noise level and seed; DeePC with
//    λ_g ‖g‖₂² for each λ_g and λ_y ‖σ_y‖₂² (λ_y = 1000), against a predictive controller on the model
//    that ctrlkit's subspace identification (identify_subspace, MOESP, n = 4) finds in the same data.
//    Both controllers estimate the present from the same latest T_ini noisy samples (DeePC through
//    y_ini, the model-based controller by a least-squares state estimate over that window). Each
//    closed loop runs 60 steps with measurement noise of the same σ; the table reports the closed-loop
//    cost Σ ‖y_k − r‖² + 0.1 ‖u_k‖² (true outputs) relative to the true-model controller without noise,
//    the mean over the seeds.
//
// The model-based controller is ctrlkit::control::LinearMpc with the same cost (no terminal weight).
//
// Expected output: equivalence errors ~1e-13; with noise, the unregularised DeePC (λ_g = 0) never
// moves (noisy data make every future consistent: it predicts y = r with u = 0, J/J* = 34); λ_g of 1
// to 10 brings it within 0.5-8.5 % of the optimum for σ up to 0.05, where the identified-model
// controller loses 41 %; at σ = 0.005 both are within 0.5 %.
//
// Options, output and exit statuses follow docs/examples.md: --help, --json, --out DIR, --no-plot.
// Writes deepc_vs_mpc_equivalence.csv (k, u and y of both loops), deepc_vs_mpc_noise.csv (the table),
// deepc_vs_mpc.png (relative cost against λ_g per noise level) and deepc_vs_mpc_equivalence.png.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <ctrlkit/control/deepc.hpp>
#include <ctrlkit/control/linear_mpc.hpp>
#include <ctrlkit/identification/subspace/identify.hpp>

#include "common/cli.hpp"
#include "common/example_support.hpp"
#include "common/output.hpp"
#include "common/plot.hpp"

namespace {

using namespace ctrlkit;

constexpr Eigen::Index t_ini = 4, horizon = 15, n_data = 200;
constexpr double u_limit = 0.6;

// Relative closed-loop cost against λ_g (log axis), one line per noise level; the identified-model
// controller as dashed lines. Variables: datafile, noises (space-separated), outfile.
constexpr std::string_view noise_script = R"gp(
set terminal pngcairo size 900,560 font ",11" noenhanced
set output outfile
set datafile separator ","
set title "Closed-loop cost relative to the true-model controller (noise-free), 60 steps"
set xlabel "lambda_g"
set ylabel "J / J*"
set logscale xy
set grid
set key top left
plot for [i=1:words(noises)] datafile using ($1==real(word(noises,i)) && $2>0 ? $2 : 1/0):3 skip 1 \
       with linespoints lw 2 lc i title "DeePC, sigma = ".word(noises,i), \
     for [i=1:words(noises)] datafile using ($1==real(word(noises,i)) && $2>0 ? $2 : 1/0):4 skip 1 \
       with lines dt 2 lw 2 lc i title "MPC on identified model, sigma = ".word(noises,i)
)gp";

// Noise-free closed loops: outputs and inputs of DeePC (lines) and the true-model controller (points).
constexpr std::string_view equivalence_script = R"gp(
set terminal pngcairo size 900,640 font ",11" noenhanced
set output outfile
set datafile separator ","
set multiplot layout 2,1 title "Noise-free data: DeePC (lines) and MPC on the true model (points)"
set grid
set ylabel "y"
plot datafile using 1:6 skip 1 with lines lw 2 title "y1 DeePC", '' using 1:8 skip 1 with points pt 6 title "y1 MPC", \
     datafile using 1:7 skip 1 with lines lw 2 title "y2 DeePC", '' using 1:9 skip 1 with points pt 6 title "y2 MPC"
set xlabel "step k"
set ylabel "u"
plot datafile using 1:2 skip 1 with steps lw 2 title "u1 DeePC", '' using 1:4 skip 1 with points pt 6 title "u1 MPC", \
     datafile using 1:3 skip 1 with steps lw 2 title "u2 DeePC", '' using 1:5 skip 1 with points pt 6 title "u2 MPC"
unset multiplot
)gp";

// Every product of this program through these two (the operand types the library's QP and MPC code
// already multiplies): each product expression of Eigen with other operand types compiles its own
// kernels, about a second each at -O2.
Eigen::MatrixXd mul(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd c(a.rows(), b.cols());
  c.noalias() = a * b;
  return c;
}
Eigen::VectorXd mul(const Eigen::MatrixXd& a, const Eigen::VectorXd& x) {
  Eigen::VectorXd y(a.rows());
  y.noalias() = a * x;
  return y;
}

struct Plant {
  Eigen::MatrixXd A, B, C, D;
};

Plant plant() {
  Plant s;
  s.A.resize(4, 4);
  s.A << 0.9, 0.2, 0.0, 0.0, -0.2, 0.9, 0.0, 0.0, 0.0, 0.0, 0.7, 0.3, 0.0, 0.0, 0.0, 0.5;
  s.B.resize(4, 2);
  s.B << 1.0, 0.0, 0.0, 0.5, 0.3, 1.0, 0.5, -0.4;
  s.C.resize(2, 4);
  s.C << 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.5;
  s.D = Eigen::MatrixXd::Zero(2, 2);
  return s;
}

// Model-based predictive controller: ctrlkit's LinearMpc on (A, B, C, D) with the cost of DeePC,
// Σ_{k<N} ‖y_k − r‖²_Q + ‖u_k‖²_R (no terminal cost: P = 0; R on u itself: no input target), |u_k| ≤
// u_limit. The present state from the latest T_ini samples: x_0 by least squares from y_ini = O_ini x_0
// + T_ini u_ini (normal equations, factorised once), then propagated through the window.
class ModelPredictive {
 public:
  ModelPredictive(const Plant& s, double r_weight) : s_(s), mpc_(make_mpc(s, r_weight)) {
    const Eigen::MatrixXd O = observability(t_ini);
    Tini_ = toeplitz(t_ini);
    Ot_ = O.transpose();
    gram_ = Eigen::LLT<Eigen::MatrixXd>(mul(Ot_, O));
  }
  // First input for the initial trajectory (stacked samples) and the constant reference r.
  Eigen::VectorXd input(const Eigen::VectorXd& u_ini, const Eigen::VectorXd& y_ini,
                        const Eigen::VectorXd& r) {
    const Eigen::Index m = s_.B.cols();
    const Eigen::VectorXd e = y_ini - mul(Tini_, u_ini);
    Eigen::VectorXd x = mul(Ot_, e);
    gram_.solveInPlace(x);
    for (Eigen::Index j = 0; j < t_ini; ++j)
      x = mul(s_.A, x) + mul(s_.B, Eigen::VectorXd(u_ini.segment(j * m, m)));
    const control::MpcResult& res = mpc_.step(x, r);
    ok_ = ok_ && res.status == control::MpcStatus::solved;
    return res.u;
  }
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  static control::LinearMpc make_mpc(const Plant& s, double r_weight) {
    const Eigen::Index n = s.A.rows(), m = s.B.cols(), p = s.C.rows();
    control::MpcWeights w;
    w.Q = Eigen::MatrixXd::Identity(p, p);
    w.R = r_weight * Eigen::MatrixXd::Identity(m, m);
    w.P = Eigen::MatrixXd::Zero(n, n);
    control::MpcConstraints c;
    c.u_min = Eigen::VectorXd::Constant(m, -u_limit);
    c.u_max = Eigen::VectorXd::Constant(m, u_limit);
    control::MpcSettings set;
    set.horizon = int(horizon);
    set.input_target = false;
    return control::LinearMpc(s.A, s.B, s.C, s.D, w, c, set);
  }
  Eigen::MatrixXd observability(Eigen::Index L) const {
    const Eigen::Index n = s_.A.rows(), p = s_.C.rows();
    Eigen::MatrixXd O(L * p, n), Ak = Eigen::MatrixXd::Identity(n, n);
    for (Eigen::Index k = 0; k < L; ++k, Ak = mul(s_.A, Ak)) O.middleRows(k * p, p) = mul(s_.C, Ak);
    return O;
  }
  Eigen::MatrixXd toeplitz(Eigen::Index L) const {  // block (k, j) = C A^(k−1−j) B (j < k), D (j = k)
    const Eigen::Index m = s_.B.cols(), p = s_.C.rows();
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(L * p, L * m);
    Eigen::MatrixXd AkB = s_.B;
    for (Eigen::Index d = 1; d < L; ++d, AkB = mul(s_.A, AkB))
      for (Eigen::Index j = 0; j + d < L; ++j) T.block((j + d) * p, j * m, p, m) = mul(s_.C, AkB);
    for (Eigen::Index k = 0; k < L; ++k) T.block(k * p, k * m, p, m) = s_.D;
    return T;
  }
  Plant s_;
  control::LinearMpc mpc_;
  Eigen::MatrixXd Tini_, Ot_;
  Eigen::LLT<Eigen::MatrixXd> gram_;
  bool ok_ = true;
};

struct Experiment {
  Eigen::MatrixXd u, y;
};

Experiment experiment(const Plant& s, double noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  Experiment e;
  e.u.resize(n_data, 2);
  e.y.resize(n_data, 2);
  // Products into preallocated vectors (GCC 12 -O2 reports a false use-after-free on the temporaries
  // of `y.row(k) = (C x + D u).transpose()`).
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4), xn(4), uk(2), yk(2);
  for (Eigen::Index k = 0; k < n_data; ++k) {
    uk(0) = uni(rng);
    uk(1) = uni(rng);
    yk.noalias() = s.C * x;
    yk.noalias() += s.D * uk;
    for (Eigen::Index i = 0; i < 2; ++i) {
      e.u(k, i) = uk(i);
      e.y(k, i) = yk(i) + noise * n01(rng);
    }
    xn.noalias() = s.A * x;
    xn.noalias() += s.B * uk;
    x = xn;
  }
  return e;
}

struct Loop {
  double cost = 0, max_u = 0;
  Eigen::MatrixXd u, y;  // steps x 2
  bool ok = true;
};

// Closed loop from x = 0 (and zero past samples) for `steps` samples; `controller(u_ini, y_ini)` returns
// the input. Measurement noise σ on the fed-back outputs; the cost uses the true outputs.
template <class Controller>
Loop closed_loop(const Plant& s, const Eigen::VectorXd& r, int steps, double noise, std::uint64_t seed,
                 Controller&& controller) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Loop L;
  L.u.resize(steps, 2);
  L.y.resize(steps, 2);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4), uini = Eigen::VectorXd::Zero(2 * t_ini), yini = uini;
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd u = controller(uini, yini);
    const Eigen::VectorXd y = mul(s.C, x) + mul(s.D, u);
    L.u.row(k) = u.transpose();
    L.y.row(k) = y.transpose();
    L.cost += (y - r).squaredNorm() + 0.1 * u.squaredNorm();
    L.max_u = std::max(L.max_u, u.lpNorm<Eigen::Infinity>());
    uini.head(2 * (t_ini - 1)) = uini.tail(2 * (t_ini - 1)).eval();
    uini.tail(2) = u;
    yini.head(2 * (t_ini - 1)) = yini.tail(2 * (t_ini - 1)).eval();
    yini.tail(2) = y;
    for (Eigen::Index i = 0; i < 2; ++i) yini(2 * (t_ini - 1) + i) += noise * n01(rng);
    x = mul(s.A, x) + mul(s.B, u);
  }
  return L;
}

control::DeepcSettings deepc_settings(double lambda_g, bool regularised) {
  control::DeepcSettings d;
  d.t_ini = t_ini;
  d.horizon = horizon;
  d.Q = Eigen::MatrixXd::Identity(2, 2);
  d.R = 0.1 * Eigen::MatrixXd::Identity(2, 2);
  d.u_min = Eigen::VectorXd::Constant(2, -u_limit);
  d.u_max = Eigen::VectorXd::Constant(2, u_limit);
  d.lambda_g = lambda_g;
  if (regularised) {
    d.slack = control::DeepcSlack::l2_squared;
    d.lambda_y = 1e3;
  }
  return d;
}

struct Row {
  double noise = 0, lambda_g = 0, deepc = 0, sysid = 0, max_u_deepc = 0, max_u_sysid = 0;
};

int run(int argc, char** argv) {
  std::vector<double> noises = {0.005, 0.01, 0.02, 0.05}, lambdas = {0, 0.1, 1, 10, 100};
  int seeds = 3, steps = 60;
  example::App app("deepc_vs_mpc",
                   "DeePC against model-based predictive control: the noise-free equivalence, "
                   "and closed-loop costs with noise against a controller on a model "
                   "identified by subspace identification from the same data.");
  app.numbers("--noise", noises, "output noise levels sigma (comma-separated)", example::Range::positive())
      .numbers("--lambda-g", lambdas, "regularisation weights lambda_g (comma-separated, 0 allowed)",
               example::Range::between(0, 1e8))
      .integer("--seeds", seeds, "experiments per noise level (costs averaged)", 1, 100)
      .integer("--steps", steps, "closed-loop steps", 5, 10000);
  if (const auto code = app.parse(argc, argv)) return *code;
  const example::OutputDir out(app.out_dir());
  std::ostream& log = app.log();
  const Plant s = plant();
  const Eigen::Vector2d r(1.0, -0.5);
  bool ok = true;

  // 1. Equivalence on noise-free data.
  const Experiment clean = experiment(s, 0.0, 1);
  control::Deepc exact(clean.u, clean.y, deepc_settings(0.0, false));
  ModelPredictive truth(s, 0.1);
  const Loop ld = closed_loop(s, r, steps, 0.0, 0, [&](const Eigen::VectorXd& ui, const Eigen::VectorXd& yi) {
    const control::DeepcResult& res = exact.step(ui, yi, r);
    if (res.status != optimization::QpStatus::solved) ok = false;
    return Eigen::VectorXd(res.u);
  });
  const Loop lm = closed_loop(s, r, steps, 0.0, 0, [&](const Eigen::VectorXd& ui, const Eigen::VectorXd& yi) {
    return truth.input(ui, yi, r);
  });
  const double du = (ld.u - lm.u).lpNorm<Eigen::Infinity>(), dy = (ld.y - lm.y).lpNorm<Eigen::Infinity>();
  const double J_star = lm.cost;
  ok = ok && truth.ok() && du <= 1e-6 && dy <= 1e-6 && ld.max_u <= u_limit + 1e-9;
  example::Csv eq(
      {"k", "u1_deepc", "u2_deepc", "u1_mpc", "u2_mpc", "y1_deepc", "y2_deepc", "y1_mpc", "y2_mpc"});
  for (int k = 0; k < steps; ++k)
    eq.row({double(k), ld.u(k, 0), ld.u(k, 1), lm.u(k, 0), lm.u(k, 1), ld.y(k, 0), ld.y(k, 1), lm.y(k, 0),
            lm.y(k, 1)});
  const auto eq_file = eq.save(out, "deepc_vs_mpc_equivalence.csv", log);

  // 2. Noise levels x λ_g, averaged over seeds.
  std::vector<Row> rows;
  for (double noise : noises) {
    std::vector<Row> block(lambdas.size());
    double sysid = 0, max_u_sysid = 0;
    for (int seed = 0; seed < seeds; ++seed) {
      const Experiment e = experiment(s, noise, 100 + std::uint64_t(seed));
      identification::subspace::SubspaceOptions so;
      so.order = 4;
      so.block_rows = 10;
      const identification::subspace::SubspaceResult id = identification::subspace::identify_subspace(e.u, e.y, so);
      ModelPredictive model({id.model.A, id.model.B, id.model.C, id.model.D}, 0.1);
      const Loop li = closed_loop(
          s, r, steps, noise, 500 + std::uint64_t(seed),
          [&](const Eigen::VectorXd& ui, const Eigen::VectorXd& yi) { return model.input(ui, yi, r); });
      ok = ok && model.ok() && li.max_u <= u_limit + 1e-9;
      sysid += li.cost / J_star / seeds;
      max_u_sysid = std::max(max_u_sysid, li.max_u);
      for (std::size_t j = 0; j < lambdas.size(); ++j) {
        control::Deepc deepc(e.u, e.y, deepc_settings(lambdas[j], true));
        const Loop l = closed_loop(s, r, steps, noise, 500 + std::uint64_t(seed),
                                   [&](const Eigen::VectorXd& ui, const Eigen::VectorXd& yi) {
                                     return Eigen::VectorXd(deepc.step(ui, yi, r).u);
                                   });
        ok = ok && l.max_u <= u_limit + 1e-9 && std::isfinite(l.cost);
        block[j].deepc += l.cost / J_star / seeds;
        block[j].max_u_deepc = std::max(block[j].max_u_deepc, l.max_u);
      }
    }
    for (std::size_t j = 0; j < lambdas.size(); ++j) {
      block[j].noise = noise;
      block[j].lambda_g = lambdas[j];
      block[j].sysid = sysid;
      block[j].max_u_sysid = max_u_sysid;
      rows.push_back(block[j]);
    }
  }
  example::Csv table(
      {"noise", "lambda_g", "J_deepc_rel", "J_sysid_mpc_rel", "max_u_deepc", "max_u_sysid_mpc"});
  for (const Row& w : rows) table.row({w.noise, w.lambda_g, w.deepc, w.sysid, w.max_u_deepc, w.max_u_sysid});
  const auto table_file = table.save(out, "deepc_vs_mpc_noise.csv", log);
  if (app.plot()) {
    std::string words;
    for (double n : noises) words += (words.empty() ? "" : " ") + example::name_part(n);
    if (example::plot(out, noise_script, {{"datafile", table_file.string()}, {"noises", words}},
                      "deepc_vs_mpc.png", log) == example::PlotOutcome::failed)
      ok = false;
    if (example::plot(out, equivalence_script, {{"datafile", eq_file.string()}},
                      "deepc_vs_mpc_equivalence.png", log) == example::PlotOutcome::failed)
      ok = false;
  }

  if (app.json()) {
    example::JsonValue items = example::JsonValue::array();
    for (const Row& w : rows)
      items.push_back({{"noise", w.noise},
                       {"lambda_g", w.lambda_g},
                       {"J_deepc_rel", w.deepc},
                       {"J_sysid_mpc_rel", w.sysid},
                       {"max_u_deepc", w.max_u_deepc},
                       {"max_u_sysid_mpc", w.max_u_sysid}});
    example::print_json({{"program", "deepc_vs_mpc"},
                         {"steps", steps},
                         {"seeds", seeds},
                         {"J_true_model", J_star},
                         {"equivalence_max_du", du},
                         {"equivalence_max_dy", dy},
                         {"noise_table", items},
                         {"ok", ok}});
  } else {
    fmt::print("\nDeePC vs MPC: 2 x 2 plant, n = 4, T_ini = {}, N = {}, |u| <= {}, r = (1, -0.5), {} steps\n",
               t_ini, horizon, u_limit, steps);
    fmt::print(
        "noise-free data: max |u_DeePC - u_MPC| = {:.2e}, max |y_DeePC - y_MPC| = {:.2e} (J* = {:.4f})\n\n",
        du, dy, J_star);
    fmt::print("closed-loop cost / J* (mean of {} experiments of {} samples)\n", seeds, n_data);
    fmt::print("  noise    lambda_g   DeePC     MPC on identified model\n");
    for (const Row& w : rows)
      fmt::print("  {:<7}  {:<8}  {:8.4f}  {:8.4f}\n", w.noise, w.lambda_g, w.deepc, w.sysid);
    fmt::print("\n{}\n", ok ? "check passed: noise-free equivalence to 1e-6, input bounds held at every step"
                            : "CHECK FAILED");
  }
  return ok ? example::exit_ok : example::exit_check_failed;
}

}  // namespace

int main(int argc, char** argv) {
  return example::guarded_main("deepc_vs_mpc", [&] { return run(argc, argv); });
}
