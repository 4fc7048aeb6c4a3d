// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Epsilon-scaled tracking gains of the feedback-linearizing controller, paper (87)-(88).

#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/analysis/stability.hpp>
#include <ctrlkit/control/reference.hpp>
#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::control {

/// Gains alpha^i = (alpha_1^i, ..., alpha_{r_i}^i) of each output i and the scale eps > 0. With
/// e_i = y_i - y_d,i, the virtual input (87) is
///   v_i = y_d,i^(r_i) - sum_{j=1..r_i} eps^(j-1-r_i) alpha_j^i e_i^(j-1),
/// so the error obeys e^(r) + (alpha_r/eps) e^(r-1) + ... + (alpha_1/eps^r) e = 0: the roots of
/// s^r + alpha_r s^(r-1) + ... + alpha_1 (the eigenvalues of the companion matrix A_L^i of (88)) divided
/// by eps. Those roots must have negative real parts.
class TrackingGains {
 public:
  /// \param alpha one coefficient vector per output, alpha[i](j-1) = alpha_j^i; its length is r_i.
  /// \param eps the scale eps > 0 (small eps: fast, high-gain tracking).
  /// \throws invalid_argument if eps <= 0, a vector is empty or longer than max_reference_order, an entry
  ///         is not finite, or a polynomial is not Hurwitz (the message gives the offending roots).
  template <class CompiledOnUse = void>
  TrackingGains(std::vector<Eigen::VectorXd> alpha, double eps) : alpha_(std::move(alpha)), eps_(eps) {
    const char* f = "ctrlkit::control::TrackingGains";
    CTRLKIT_REQUIRE(eps > 0 && std::isfinite(eps), f, "eps: expected > 0, got ", eps);
    for (std::size_t i = 0; i < alpha_.size(); ++i) {
      const auto& a = alpha_[i];
      CTRLKIT_REQUIRE(a.size() >= 1 && a.size() <= max_reference_order, f, "alpha[", i, "]: expected 1..",
                      max_reference_order, " coefficients, got ", a.size());
      CTRLKIT_REQUIRE(a.allFinite(), f, "alpha[", i, "]: expected finite coefficients");
      const Eigen::VectorXcd roots = analysis::poles_from_gains(a);
      CTRLKIT_REQUIRE((roots.real().array() < 0).all(), f, "alpha[", i,
                      "]: expected a Hurwitz polynomial s^r + alpha_r s^(r-1) + ... + alpha_1, got roots ",
                      roots.transpose());
    }
  }

  /// The same coefficients for `outputs` outputs (the paper: alpha = (1000, 1000) for all five joints).
  template <class CompiledOnUse = void>
  [[nodiscard]] static TrackingGains uniform(int outputs, const Eigen::VectorXd& alpha, double eps) {
    return TrackingGains(std::vector<Eigen::VectorXd>(static_cast<std::size_t>(outputs), alpha), eps);
  }

  /// Gains placing the error poles of output i at `poles[i]` (for eps = 1; they scale as 1/eps).
  /// \throws invalid_argument if a pole set is not closed under conjugation or not in the open left
  ///         half-plane (see `analysis::gains_from_poles`).
  template <class CompiledOnUse = void>
  [[nodiscard]] static TrackingGains from_poles(const std::vector<Eigen::VectorXcd>& poles, double eps) {
    std::vector<Eigen::VectorXd> alpha;
    for (const auto& p : poles) alpha.push_back(analysis::gains_from_poles(p));
    return TrackingGains(std::move(alpha), eps);
  }

  /// Number of outputs.
  [[nodiscard]] int outputs() const { return static_cast<int>(alpha_.size()); }
  /// r_i, the number of coefficients of output i.
  [[nodiscard]] int order(int i) const {
    return static_cast<int>(alpha_[static_cast<std::size_t>(i)].size());
  }
  /// alpha^i.
  [[nodiscard]] const Eigen::VectorXd& alpha(int i) const { return alpha_[static_cast<std::size_t>(i)]; }
  /// eps.
  [[nodiscard]] double eps() const { return eps_; }

  /// Virtual input of output i, (87): `lie(k)` = L_f^k h_i(x) for k < r_i, `ref` row i = y_d,i and its
  /// derivatives up to r_i. Templated so that AD scalars can pass through the state-dependent part.
  template <class S, class LieValues, int P>
  [[nodiscard]] S virtual_input(int i, const LieValues& lie, const ReferenceDerivatives<P>& ref) const {
    const Eigen::VectorXd& a = alpha(i);
    const int r = static_cast<int>(a.size());
    S v = S(ref(i, r));
    double scale = 1.0;  // eps^(j-1-r), built from j = r down to 1
    for (int j = r; j >= 1; --j) {
      scale /= eps_;
      v -= (scale * a(j - 1)) * (lie(j - 1) - S(ref(i, j - 1)));
    }
    return v;
  }

 private:
  std::vector<Eigen::VectorXd> alpha_;
  double eps_;
};

}  // namespace ctrlkit::control
