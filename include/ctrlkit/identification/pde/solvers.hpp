// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Pseudo-spectral solvers on a periodic 1-D domain that generate PDE-FIND's data: ETDRK4
/// (Kassam & Trefethen 2005) for u_t = sum_j c_j d^j u/dx^j + a u u_x (KdV, Burgers,
/// Kuramoto-Sivashinsky) and Strang split-step Fourier for the nonlinear Schroedinger equation
/// u_t = i (alpha u_xx + beta |u|^2 u). Not part of the `pde.hpp` umbrella: include this header directly.

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <initializer_list>
#include <numbers>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/FFT>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/pde/field.hpp>

namespace ctrlkit::identification::pde {

/// A periodic domain [start, start + length) sampled at `points` nodes start + i length / points,
/// i = 0..points-1 (one period, no repeated end point: the x grid `FieldData` and the spectral
/// derivative expect).
struct PeriodicDomain {
  double start = 0.0;                      ///< first node
  double length = 2.0 * std::numbers::pi;  ///< period (> 0)
  Eigen::Index points = 256;               ///< number of nodes (even, >= 8)
  /// The nodes x_i = start + i length / points.
  [[nodiscard]] Eigen::VectorXd nodes() const {
    Eigen::VectorXd x(points);
    for (Eigen::Index i = 0; i < points; ++i) x(i) = start + double(i) * length / double(points);
    return x;
  }
};

/// u_t = sum_{j=0..4} linear[j] d^j u / dx^j + advection u u_x on a periodic domain: the semilinear
/// PDEs that ETDRK4 integrates here, with L = sum_j linear[j] (i k)^j diagonal in Fourier space and
/// the nonlinear term written as advection (u^2 / 2)_x. KdV: linear[3] = -1, advection = -6;
/// Burgers: linear[2] = nu, advection = -1; Kuramoto-Sivashinsky: linear[2] = linear[4] = -1,
/// advection = -1.
struct SemilinearPde {
  std::array<double, 5> linear{};  ///< c_0..c_4
  double advection = 0.0;          ///< a
};

/// Options of `etdrk4`.
struct Etdrk4Options {
  double dt = 1e-3;  ///< largest step (> 0); each sampling interval takes equal steps no larger
  /// 2/3 rule: the Fourier modes |m| >= points / 3 are removed from the initial data and from the
  /// nonlinear term, so the quadratic product u^2 aliases nothing into the kept modes.
  bool dealias = true;
};

/// The nonlinear Schroedinger equation u_t = i (dispersion u_xx + nonlinearity |u|^2 u). Table 1 of
/// PDE-FIND: i u_t + 0.5 u_xx + |u|^2 u = 0, i.e. dispersion 0.5, nonlinearity 1 (focusing).
struct NlsPde {
  double dispersion = 0.5;    ///< alpha
  double nonlinearity = 1.0;  ///< beta
};

/// What a solver returns: the samples, or the status of a failed integration.
struct Simulation {
  /// success, or integration_failure if the state became non-finite (a blow-up: an unstable PDE or
  /// a step too large for the explicit nonlinear part).
  Status status = Status::success;
  std::optional<FieldData> field;  ///< u(x, t) at the sample times (set iff status == success)
  double reached = 0.0;            ///< the last time at which the state was finite
  Eigen::Index steps = 0;          ///< number of time steps taken
};

namespace detail {

/// Validates what every solver takes. \throws ctrlkit::invalid_argument naming `fn`.
template <class CompiledOnUse = void>
UniformGrid check_solver_input(const char* fn, const PeriodicDomain& d, Eigen::Index u0_size, bool u0_finite,
                               const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times,
                               double dt) {
  CTRLKIT_REQUIRE(d.length > 0.0 && std::isfinite(d.length), fn, "domain length: expected > 0, got ",
                  d.length);
  CTRLKIT_REQUIRE(std::isfinite(d.start), fn, "domain start: expected a finite value, got ", d.start);
  CTRLKIT_REQUIRE(d.points >= 8 && d.points % 2 == 0, fn, "points: expected an even number >= 8, got ",
                  d.points);
  CTRLKIT_REQUIRE(dt > 0.0 && std::isfinite(dt), fn, "dt: expected > 0, got ", dt);
  CTRLKIT_REQUIRE(u0_size == d.points, fn, "initial data: expected ", d.points,
                  " values (one per node), got ", u0_size);
  CTRLKIT_REQUIRE(u0_finite, fn, "initial data: expected finite values, got a NaN or infinity");
  const UniformGrid t = make_uniform_grid<CompiledOnUse>(times, fn, "times");
  CTRLKIT_REQUIRE(t.start >= 0.0, fn,
                  "times: expected a first sample time >= 0 (the initial data is at 0), got ", t.start);
  return t;
}

/// The number of equal steps no larger than dt that cover `span`.
inline Eigen::Index steps_for(double span, double dt) {
  return std::max<Eigen::Index>(1, Eigen::Index(std::ceil(span / dt * (1.0 - 1e-12))));
}

/// ETDRK4 in Fourier space on the half spectrum of a real field (Kassam & Trefethen 2005).
template <class CompiledOnUse = void>
class Etdrk4 {
 public:
  using Spectrum = on_use_t<Eigen::VectorXcd, CompiledOnUse>;

  Etdrk4(const SemilinearPde& pde, const PeriodicDomain& d, bool dealias)
      : n_(d.points), m_(d.points / 2 + 1), pde_(pde) {
    fft_.SetFlag(Eigen::FFT<double>::HalfSpectrum);
    ik_.resize(m_);
    l_.resize(m_);
    keep_.resize(m_);
    for (Eigen::Index m = 0; m < m_; ++m) {
      // Kassam & Trefethen's convention: the Nyquist mode has wavenumber 0 (it stays real).
      const double k = m == n_ / 2 ? 0.0 : 2.0 * std::numbers::pi * double(m) / d.length;
      ik_(m) = std::complex<double>(0.0, k);
      std::complex<double> l = 0.0, p = 1.0;
      for (int j = 0; j < 5; ++j, p *= ik_(m)) l += pde.linear[std::size_t(j)] * p;
      l_(m) = l;
      keep_(m) = !dealias || 3 * m < n_ ? 1.0 : 0.0;
    }
    derivative_ = (0.5 * pde.advection) * keep_.template cast<std::complex<double>>().cwiseProduct(ik_);
    for (Spectrum* b : {&nv_, &na_, &nb_, &nc_, &a_, &b_, &c_}) b->resize(m_);
  }

  /// The spectrum of real values u (the 2/3 rule's projection applied).
  Spectrum forward(const on_use_t<Eigen::VectorXd, CompiledOnUse>& u) {
    real_.assign(u.data(), u.data() + u.size());
    fft_.fwd(spec_, real_);
    Spectrum v(m_);
    for (Eigen::Index m = 0; m < m_; ++m) v(m) = spec_[std::size_t(m)] * keep_(m);
    return v;
  }

  /// The real values of spectrum v.
  on_use_t<Eigen::VectorXd, CompiledOnUse> inverse(const Spectrum& v) {
    spec_.assign(v.data(), v.data() + v.size());
    fft_.inv(real_, spec_, n_);
    return Eigen::Map<const on_use_t<Eigen::VectorXd, CompiledOnUse>>(real_.data(), n_);
  }

  /// One step of size h (coefficients recomputed when h changes).
  void step(Spectrum& v, double h) {
    if (h != h_) coefficients(h);
    // Member buffers: a step allocates nothing (4 nonlinear evaluations of 2 FFTs each).
    nonlinear(v, nv_);
    a_ = e2_.cwiseProduct(v) + q_.cwiseProduct(nv_);
    nonlinear(a_, na_);
    b_ = e2_.cwiseProduct(v) + q_.cwiseProduct(na_);
    nonlinear(b_, nb_);
    c_ = e2_.cwiseProduct(a_) + q_.cwiseProduct(2.0 * nb_ - nv_);
    nonlinear(c_, nc_);
    v = e_.cwiseProduct(v) + f1_.cwiseProduct(nv_) + 2.0 * f2_.cwiseProduct(na_ + nb_) +
        f3_.cwiseProduct(nc_);
  }

 private:
  // out = N(v) = advection (u^2 / 2)_x in Fourier space, with the 2/3 rule's mask.
  void nonlinear(const Spectrum& v, Spectrum& out) {
    spec_.assign(v.data(), v.data() + v.size());
    fft_.inv(real_, spec_, n_);
    for (double& r : real_) r *= r;
    fft_.fwd(spec_, real_);
    for (Eigen::Index m = 0; m < m_; ++m) out(m) = spec_[std::size_t(m)] * derivative_(m);
  }

  // E = e^{hL}, E2 = e^{hL/2}, and Q, f1, f2, f3 of Kassam & Trefethen's eq. (2.5)-(2.6), each phi-function
  // evaluated as the mean over M = 32 points of the circle of radius 1 around hL (Cauchy's formula), which
  // avoids the cancellation of the direct formulas for small |hL|. The full circle serves complex L (KdV).
  void coefficients(double h) {
    constexpr int M = 32;
    h_ = h;
    e_.resize(m_), e2_.resize(m_), q_.resize(m_), f1_.resize(m_), f2_.resize(m_), f3_.resize(m_);
    for (Eigen::Index m = 0; m < m_; ++m) {
      const std::complex<double> hl = h * l_(m);
      e_(m) = std::exp(hl);
      e2_(m) = std::exp(hl / 2.0);
      std::complex<double> q = 0.0, f1 = 0.0, f2 = 0.0, f3 = 0.0;
      for (int j = 0; j < M; ++j) {
        const std::complex<double> z = hl + std::polar(1.0, 2.0 * std::numbers::pi * (j + 0.5) / M);
        const std::complex<double> ez = std::exp(z), ez2 = std::exp(z / 2.0), z3 = z * z * z;
        q += (ez2 - 1.0) / z;
        f1 += (-4.0 - z + ez * (4.0 - 3.0 * z + z * z)) / z3;
        f2 += (2.0 + z + ez * (-2.0 + z)) / z3;
        f3 += (-4.0 - 3.0 * z - z * z + ez * (4.0 - z)) / z3;
      }
      q_(m) = h * q / double(M);
      f1_(m) = h * f1 / double(M);
      f2_(m) = h * f2 / double(M);
      f3_(m) = h * f3 / double(M);
    }
  }

  Eigen::Index n_, m_;
  SemilinearPde pde_;
  Eigen::FFT<double> fft_;
  std::vector<double> real_;
  std::vector<std::complex<double>> spec_;
  Spectrum ik_, l_, e_, e2_, q_, f1_, f2_, f3_;
  Spectrum derivative_;                     // keep * advection / 2 * ik
  Spectrum nv_, na_, nb_, nc_, a_, b_, c_;  // step buffers
  on_use_t<Eigen::VectorXd, CompiledOnUse> keep_;
  double h_ = -1.0;
};

}  // namespace detail

namespace detail {

/// `etdrk4` with the name `fn` of the public function in its messages.
template <class CompiledOnUse = void>
Simulation run_etdrk4(const char* fn, const SemilinearPde& pde, const PeriodicDomain& domain,
                      const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& u0,
                      const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times,
                      const Etdrk4Options& options) {
  const UniformGrid tg =
      detail::check_solver_input<CompiledOnUse>(fn, domain, u0.size(), u0.allFinite(), times, options.dt);
  for (std::size_t j = 0; j < pde.linear.size(); ++j)
    CTRLKIT_REQUIRE(std::isfinite(pde.linear[j]), fn, "linear coefficient ", j,
                    ": expected a finite value, got ", pde.linear[j]);
  CTRLKIT_REQUIRE(std::isfinite(pde.advection), fn, "advection: expected a finite value, got ",
                  pde.advection);
  detail::Etdrk4<CompiledOnUse> solver(pde, domain, options.dealias);
  typename detail::Etdrk4<CompiledOnUse>::Spectrum v = solver.forward(u0);
  on_use_t<Eigen::MatrixXd, CompiledOnUse> u(domain.points, tg.size);
  Simulation out;
  double now = 0.0;
  for (Eigen::Index j = 0; j < tg.size; ++j) {
    const double target = tg[j];
    if (target > now) {
      // Every interval after the first spans the grid's step exactly, so h is the same bit pattern
      // and the coefficients (32 exponentials a mode) are computed twice at most, not once a sample.
      const double span = j == 0 ? target - now : tg.step;
      const Eigen::Index k = detail::steps_for(span, options.dt);
      const double h = span / double(k);
      for (Eigen::Index s = 0; s < k; ++s) {
        solver.step(v, h);
        ++out.steps;
        if (!v.allFinite()) {
          out.status = Status::integration_failure;
          return out;
        }
        out.reached = now + double(s + 1) * h;
      }
      now = target;
    }
    out.reached = now;
    u.col(j) = solver.inverse(v);
  }
  out.field.emplace(domain.nodes(), times, std::vector<Eigen::MatrixXd>{std::move(u)});
  return out;
}

}  // namespace detail

/// Integrates the semilinear PDE `pde` from u(x, 0) = u0 (values at `domain.nodes()`) by ETDRK4
/// (Kassam & Trefethen, SIAM J. Sci. Comput. 26(4), 2005: 4th order in the step) and samples it at
/// `times` (uniform, first time >= 0; sampled at t_0 + j step of its grid, which `FieldData` takes it
/// for). Between two sample times it takes equal steps no larger than `options.dt`, the same number
/// for every interval after the first. With `options.dealias` (default) the 2/3 rule is applied (the sampled
/// field then holds only the modes |m| < points / 3; u0's other modes are removed at t = 0). \return the
/// field (x = domain.nodes(), t = times), or status integration_failure if the state became non-finite
/// (`reached`: the last finite time). \throws ctrlkit::invalid_argument on a non-positive domain length or
/// dt, an odd number of points or fewer than 8, u0 of the wrong size or non-finite, or times not uniform,
/// fewer than 2 or before 0.
template <class CompiledOnUse = void>
[[nodiscard]] Simulation etdrk4(const SemilinearPde& pde, const PeriodicDomain& domain,
                                const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& u0,
                                const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times,
                                const Etdrk4Options& options = {}) {
  return detail::run_etdrk4<CompiledOnUse>("ctrlkit::identification::pde::etdrk4", pde, domain, u0, times,
                                           options);
}

/// KdV u_t = -6 u u_x - u_xxx by `etdrk4` (2/3-rule dealiasing; see there for the arguments).
/// \throws ctrlkit::invalid_argument as `etdrk4`.
template <class CompiledOnUse = void>
[[nodiscard]] Simulation simulate_kdv(const PeriodicDomain& domain,
                                      const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& u0,
                                      const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times,
                                      double dt) {
  SemilinearPde pde;
  pde.linear[3] = -1.0;
  pde.advection = -6.0;
  return detail::run_etdrk4<CompiledOnUse>("ctrlkit::identification::pde::simulate_kdv", pde, domain, u0,
                                           times, Etdrk4Options{dt, true});
}

/// Burgers u_t = -u u_x + nu u_xx by `etdrk4` (2/3-rule dealiasing).
/// \throws ctrlkit::invalid_argument if nu <= 0, and as `etdrk4`.
template <class CompiledOnUse = void>
[[nodiscard]] Simulation simulate_burgers(
    const PeriodicDomain& domain, double nu,
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& u0,
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times, double dt) {
  constexpr const char* fn = "ctrlkit::identification::pde::simulate_burgers";
  CTRLKIT_REQUIRE(nu > 0.0 && std::isfinite(nu), fn, "nu: expected > 0, got ", nu);
  SemilinearPde pde;
  pde.linear[2] = nu;
  pde.advection = -1.0;
  return detail::run_etdrk4<CompiledOnUse>(fn, pde, domain, u0, times, Etdrk4Options{dt, true});
}

/// Kuramoto-Sivashinsky u_t = -u u_x - u_xx - u_xxxx by `etdrk4` (2/3-rule dealiasing).
/// \throws ctrlkit::invalid_argument as `etdrk4`.
template <class CompiledOnUse = void>
[[nodiscard]] Simulation simulate_kuramoto_sivashinsky(
    const PeriodicDomain& domain, const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& u0,
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times, double dt) {
  SemilinearPde pde;
  pde.linear[2] = -1.0;
  pde.linear[4] = -1.0;
  pde.advection = -1.0;
  return detail::run_etdrk4<CompiledOnUse>("ctrlkit::identification::pde::simulate_kuramoto_sivashinsky", pde,
                                           domain, u0, times, Etdrk4Options{dt, true});
}

/// The NLS u_t = i (alpha u_xx + beta |u|^2 u) from u(x, 0) = u0 by Strang split-step Fourier
/// (half a step of the exact nonlinear flow u e^{i beta |u|^2 h / 2}, a step of the exact linear flow
/// e^{-i alpha k^2 h} in Fourier space, half a nonlinear step: 2nd order in h; both flows preserve
/// |u| pointwise resp. in Fourier space, so the discrete mass sum |u|^2 is conserved to rounding).
/// Sampled at `times` as `etdrk4` does; no dealiasing (the cubic term is applied in physical space).
/// \return a complex field, or status integration_failure if the state became non-finite.
/// \throws ctrlkit::invalid_argument on non-finite alpha or beta, and as `etdrk4`.
template <class CompiledOnUse = void>
[[nodiscard]] Simulation simulate_nls(const PeriodicDomain& domain,
                                      const Eigen::Ref<const on_use_t<Eigen::VectorXcd, CompiledOnUse>>& u0,
                                      const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times,
                                      double dt, const NlsPde& pde = {}) {
  constexpr const char* fn = "ctrlkit::identification::pde::simulate_nls";
  const UniformGrid tg =
      detail::check_solver_input<CompiledOnUse>(fn, domain, u0.size(), u0.allFinite(), times, dt);
  CTRLKIT_REQUIRE(std::isfinite(pde.dispersion) && std::isfinite(pde.nonlinearity), fn,
                  "coefficients: expected finite values, got dispersion ", pde.dispersion,
                  " and nonlinearity ", pde.nonlinearity);
  const Eigen::Index n = domain.points;
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> u(u0.data(), u0.data() + n), spec;
  std::vector<double> k2(static_cast<std::size_t>(n));
  for (Eigen::Index m = 0; m < n; ++m) {
    const double k = 2.0 * std::numbers::pi * double(m <= n / 2 ? m : m - n) / domain.length;
    k2[std::size_t(m)] = k * k;
  }
  std::vector<std::complex<double>> linear(static_cast<std::size_t>(n));
  double h_linear = -1.0;
  // The exact nonlinear flow over time tau: |u| does not change, so two half steps are one full step.
  const auto nonlinear = [&](double tau) {
    for (std::complex<double>& z : u) z *= std::polar(1.0, pde.nonlinearity * std::norm(z) * tau);
  };
  on_use_t<Eigen::MatrixXd, CompiledOnUse> re(n, tg.size), im(n, tg.size);
  Simulation out;
  double now = 0.0;
  for (Eigen::Index j = 0; j < tg.size; ++j) {
    const double target = tg[j];
    if (target > now) {
      const double span = j == 0 ? target - now : tg.step;  // one h for every interval (see etdrk4)
      const Eigen::Index steps = detail::steps_for(span, dt);
      const double h = span / double(steps);
      if (h != h_linear) {
        h_linear = h;
        for (std::size_t m = 0; m < k2.size(); ++m) linear[m] = std::polar(1.0, -pde.dispersion * k2[m] * h);
      }
      for (Eigen::Index s = 0; s < steps; ++s) {
        // Strang: N(h/2) L(h) N(h/2); the closing half step of one step and the opening one of the
        // next are merged into N(h) inside a sampling interval.
        if (s == 0) nonlinear(h / 2.0);
        fft.fwd(spec, u);
        for (std::size_t m = 0; m < spec.size(); ++m) spec[m] *= linear[m];
        fft.inv(u, spec);
        nonlinear(s + 1 < steps ? h : h / 2.0);
        ++out.steps;
        bool finite = true;
        for (const std::complex<double>& z : u)
          finite = finite && std::isfinite(z.real()) && std::isfinite(z.imag());
        if (!finite) {
          out.status = Status::integration_failure;
          return out;
        }
        out.reached = now + double(s + 1) * h;
      }
      now = target;
    }
    out.reached = now;
    for (Eigen::Index i = 0; i < n; ++i) {
      re(i, j) = u[std::size_t(i)].real();
      im(i, j) = u[std::size_t(i)].imag();
    }
  }
  out.field.emplace(FieldData::complex(domain.nodes(), times, {std::move(re)}, {std::move(im)}));
  return out;
}

}  // namespace ctrlkit::identification::pde
