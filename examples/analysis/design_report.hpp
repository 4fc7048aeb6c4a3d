// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// design_report's two halves. The model half (design_report_<model>.cpp, one translation unit per
// model: the models, their automatic differentiation and the CVODE loop) fills a ModelRun with plain
// numbers; the report half (design_report.cpp: certificates, bounds, printing) never instantiates a
// model. Each half compiles on its own, so no translation unit pays for all three models.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace design_report {

// The design to report, every value filled in (the model's own design where the user gave none).
struct Settings {
  std::string model = "biped";
  double eps = 0.1, tf = 10, reference = 0, amplitude = 1, omega = 1, theta0 = 0.2, box = 0.3;
  std::vector<double> alpha;
  std::string reading = "corrected";
};

// What the model half computes.
struct ModelRun {
  std::string error;           // non-empty: the design cannot be reported (message for the user, exit 2)
  std::string reference_text;  // y_d as a formula, e.g. "0" or "-cos t"
  int outputs = 0, states = 0;
  std::vector<int> degrees;
  bool involutive = false;
  double involutivity_residual = 0;
  std::vector<Eigen::MatrixXd> decoupling;  // A(x) at each box sample
  std::vector<Eigen::MatrixXd> Phi;         // unscaled disturbance gains (entrywise max over the box)
  bool phi_state_dependent = false;
  // Closed loop: scaled errors e_bar_i = (e_i, eps e_i', ..., eps^{r-1} e_i^{(r-1)}) at each output time.
  std::vector<Eigen::VectorXd> e0;              // at t = 0, per output
  std::vector<double> t;                        // output times reached
  std::vector<std::vector<Eigen::VectorXd>> e;  // e[k][i]: sample k, output i
  std::vector<double> max_abs_u;                // max_j |u_j| at each output time
  bool integration_ok = true;
  int cvode_flag = 0;
  double t_reached = 0;
  std::string status;   // the simulation's Status, e.g. "integration_failure"
  std::string message;  // the simulation's message when it failed (the CVODE flag and a hint)
};

// The ModelRun of each model for settings whose defaults are filled in (design_report.cpp).
ModelRun run_biped(const Settings& s);
ModelRun run_atan(const Settings& s);
ModelRun run_flexible(const Settings& s);

}  // namespace design_report
