// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Reference signals for tracking controllers: each returns y_d(t) and its time derivatives.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <numbers>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/types.hpp>

namespace ctrlkit::control {

/// Highest reference derivative a tracking controller asks for (relative degrees up to this).
inline constexpr int max_reference_order = 8;

/// `P` x (order + 1) block of reference derivatives: column k holds d^k y_d / dt^k. Its storage is
/// fixed-size (no allocation), with at most `max_reference_order + 1` columns.
template <int P>
using ReferenceDerivatives =
    Eigen::Matrix<double, P, Eigen::Dynamic, (P == 1 ? Eigen::RowMajor : Eigen::ColMajor), P,
                  max_reference_order + 1>;

/// A reference for `P` outputs: `r.derivatives(t, order)` gives y_d and its derivatives up to `order`.
template <class R, int P>
concept ReferenceSignal = requires(const R& r, double t, int order) {
  { r.derivatives(t, order) } -> std::convertible_to<ReferenceDerivatives<P>>;
};

namespace detail {
template <class CompiledOnUse = void>
void require_order(int order, const char* func) {
  CTRLKIT_REQUIRE(order >= 0 && order <= max_reference_order, func, "order: expected 0..",
                  max_reference_order, ", got ", order);
}
}  // namespace detail

/// A constant set point y_d(t) = c; every derivative is zero. The paper's design uses c = 0.
template <int P>
class ConstantReference {
 public:
  /// \param value the set point, one entry per output.
  explicit ConstantReference(const Vector<double, P>& value) : value_(value) {}

  /// y_d and its derivatives up to `order` at time `t`.
  /// \throws invalid_argument if `order` is outside 0..max_reference_order.
  [[nodiscard]] ReferenceDerivatives<P> derivatives(double /*t*/, int order) const {
    detail::require_order(order, "ctrlkit::control::ConstantReference::derivatives");
    ReferenceDerivatives<P> d = ReferenceDerivatives<P>::Zero(value_.size(), order + 1);
    d.col(0) = value_;
    return d;
  }

 private:
  Vector<double, P> value_;
};

/// y_d,i(t) = offset_i + amplitude_i sin(omega_i t + phase_i), e.g. -cos t = sin(t - pi/2).
template <int P>
class SinusoidReference {
 public:
  /// \param amplitude one entry per output.
  /// \param omega angular frequencies [rad/s], same size.
  /// \param phase phases [rad], same size.
  /// \param offset offsets, same size.
  /// \throws invalid_argument on mismatched sizes.
  SinusoidReference(const Vector<double, P>& amplitude, const Vector<double, P>& omega,
                    const Vector<double, P>& phase, const Vector<double, P>& offset)
      : amplitude_(amplitude), omega_(omega), phase_(phase), offset_(offset) {
    const char* f = "ctrlkit::control::SinusoidReference";
    CTRLKIT_REQUIRE_SIZE(omega, amplitude.size(), 1, f, "omega");
    CTRLKIT_REQUIRE_SIZE(phase, amplitude.size(), 1, f, "phase");
    CTRLKIT_REQUIRE_SIZE(offset, amplitude.size(), 1, f, "offset");
  }

  /// y_d and its derivatives up to `order`: d^k/dt^k sin(w t + p) = w^k sin(w t + p + k pi/2).
  /// \throws invalid_argument if `order` is outside 0..max_reference_order.
  [[nodiscard]] ReferenceDerivatives<P> derivatives(double t, int order) const {
    detail::require_order(order, "ctrlkit::control::SinusoidReference::derivatives");
    ReferenceDerivatives<P> d(amplitude_.size(), order + 1);
    for (Eigen::Index i = 0; i < amplitude_.size(); ++i) {
      double wk = 1.0;
      for (int k = 0; k <= order; ++k) {
        d(i, k) = amplitude_(i) * wk * std::sin(omega_(i) * t + phase_(i) + k * (std::numbers::pi / 2));
        wk *= omega_(i);
      }
      d(i, 0) += offset_(i);
    }
    return d;
  }

 private:
  Vector<double, P> amplitude_, omega_, phase_, offset_;
};

/// Minimum-jerk transition from `start` (held before `t0`) to `goal` (held after `t1`): the quintic
/// s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = (t - t0)/(t1 - t0), with zero velocity and
/// acceleration at both ends. Derivatives of order 1..5 are exact; higher ones are zero.
template <int P>
class MinimumJerkReference {
 public:
  /// \throws invalid_argument unless t1 > t0 and the sizes agree.
  MinimumJerkReference(const Vector<double, P>& start, const Vector<double, P>& goal, double t0, double t1)
      : start_(start), goal_(goal), t0_(t0), t1_(t1) {
    const char* f = "ctrlkit::control::MinimumJerkReference";
    CTRLKIT_REQUIRE_SIZE(goal, start.size(), 1, f, "goal");
    CTRLKIT_REQUIRE(t1 > t0, f, "expected t1 > t0, got t0 = ", t0, ", t1 = ", t1);
  }

  /// y_d and its derivatives up to `order` at time `t`.
  /// \throws invalid_argument if `order` is outside 0..max_reference_order.
  [[nodiscard]] ReferenceDerivatives<P> derivatives(double t, int order) const {
    detail::require_order(order, "ctrlkit::control::MinimumJerkReference::derivatives");
    const double T = t1_ - t0_;
    const double tau = std::clamp((t - t0_) / T, 0.0, 1.0);
    const bool moving = t > t0_ && t < t1_;
    // Coefficients of s(tau) = sum c_k tau^k, differentiated term by term.
    double c[6] = {0, 0, 0, 10, -15, 6};
    ReferenceDerivatives<P> d(start_.size(), order + 1);
    double scale = 1.0;  // (1/T)^k
    for (int k = 0; k <= order; ++k) {
      double s = 0.0, p = 1.0;
      for (int j = 0; j < 6; ++j) {
        s += c[j] * p;
        p *= tau;
      }
      const double sk = (k == 0) ? s : (moving ? s * scale : 0.0);
      d.col(k) = (k == 0 ? start_ : Vector<double, P>::Zero(start_.size())) + sk * (goal_ - start_);
      for (int j = 0; j < 5; ++j) c[j] = (j + 1) * c[j + 1];  // differentiate the polynomial
      c[5] = 0;
      scale /= T;
    }
    return d;
  }

 private:
  Vector<double, P> start_, goal_;
  double t0_, t1_;
};

}  // namespace ctrlkit::control
