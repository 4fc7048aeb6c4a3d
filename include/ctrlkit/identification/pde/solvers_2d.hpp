// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// Pseudo-spectral ETDRK4 solvers on a periodic 2-D box that generate PDE-FIND's two-dimensional
/// data: the lambda-omega reaction-diffusion system and the vorticity form of the incompressible
/// Navier-Stokes equations. The stiff Laplacian is integrated exactly (exponential time differencing,
/// Kassam & Trefethen 2005, 4th order in the step), the nonlinear terms explicitly in physical space
/// with the 2/3 rule applied along both axes. The 2-D FFT is Eigen's 1-D FFT along the columns, then
/// along the rows. Not part of the `pde.hpp` umbrella: include this header directly.

#include <cmath>
#include <complex>
#include <numbers>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/FFT>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/identification/pde/field.hpp>
#include <ctrlkit/identification/pde/solvers.hpp>

namespace ctrlkit::identification::pde {

/// The lambda-omega reaction-diffusion system of PDE-FIND's Table 1:
/// u_t = d_u lap(u) + lambda(A) u - omega(A) v, v_t = d_v lap(v) + omega(A) u + lambda(A) v with
/// A^2 = u^2 + v^2, lambda(A) = 1 - A^2, omega(A) = -beta A^2. Expanded (the terms PDE-FIND finds):
/// u_t = d_u lap(u) + u - u^3 - u v^2 + beta (u^2 v + v^3), v_t = d_v lap(v) + v - u^2 v - v^3
/// - beta (u^3 + u v^2). Table 1 (and PDE-FIND's data script): d_u = d_v = 0.1, beta = 1.
struct ReactionDiffusionPde {
  double diffusion_u = 0.1;  ///< d_u (>= 0)
  double diffusion_v = 0.1;  ///< d_v (>= 0)
  double beta = 1.0;         ///< beta
};

/// What a 2-D solver returns: the grid and the sampled components, or the status of a failed run.
/// Component c is an (nx ny) x nt matrix: row i + nx j holds the node (x(i), y(j)), column k the
/// time t(k) (x fastest, as a column-major nx x ny array flattened).
struct Simulation2d {
  /// success, or integration_failure if the state became non-finite.
  Status status = Status::success;
  Eigen::VectorXd x;                        ///< x nodes (nx)
  Eigen::VectorXd y;                        ///< y nodes (ny)
  Eigen::VectorXd t;                        ///< sample times (nt); empty unless status == success
  std::vector<Eigen::MatrixXd> components;  ///< RD: {u, v}; Navier-Stokes: {omega}
  double reached = 0.0;                     ///< the last time at which the state was finite
  Eigen::Index steps = 0;                   ///< number of time steps taken
};

namespace detail {

/// Validates a 2-D solver's domain, step and times. \throws ctrlkit::invalid_argument naming `fn`.
template <class CompiledOnUse = void>
UniformGrid check_solver_2d_input(const char* fn, const PeriodicDomain& dx, const PeriodicDomain& dy,
                                  const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times,
                                  double dt) {
  for (const auto& [d, name] : {std::pair{&dx, "x"}, std::pair{&dy, "y"}}) {
    CTRLKIT_REQUIRE(d->length > 0.0 && std::isfinite(d->length), fn, name,
                    " domain length: expected > 0, got ", d->length);
    CTRLKIT_REQUIRE(std::isfinite(d->start), fn, name, " domain start: expected a finite value, got ",
                    d->start);
    CTRLKIT_REQUIRE(d->points >= 8 && d->points % 2 == 0, fn, name,
                    " points: expected an even number >= 8, got ", d->points);
  }
  CTRLKIT_REQUIRE(dt > 0.0 && std::isfinite(dt), fn, "dt: expected > 0, got ", dt);
  const UniformGrid t = make_uniform_grid<CompiledOnUse>(times, fn, "times");
  CTRLKIT_REQUIRE(t.start >= 0.0, fn,
                  "times: expected a first sample time >= 0 (the initial data is at 0), got ", t.start);
  return t;
}

/// Checks one component's initial data: nx ny finite values. \throws ctrlkit::invalid_argument.
template <class CompiledOnUse = void>
void check_initial_2d(const char* fn, const char* name, Eigen::Index expected,
                      const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& u0) {
  CTRLKIT_REQUIRE(u0.size() == expected, fn, "initial ", name, ": expected ", expected,
                  " values (nx ny, index i + nx j), got ", u0.size());
  CTRLKIT_REQUIRE(u0.allFinite(), fn, "initial ", name, ": expected finite values, got a NaN or infinity");
}

/// ETDRK4 for C components v_c' = L_c v_c + N_c(v) on the full 2-D spectrum, L_c = -d_c (kx^2 + ky^2)
/// diagonal. `Nonlinear` is called as n(spectra, out) with masked spectra and must return masked
/// spectra of N.
template <class CompiledOnUse = void>
class Etdrk4Box {
 public:
  using Spectrum = on_use_t<Eigen::ArrayXXcd, CompiledOnUse>;
  using Real = on_use_t<Eigen::ArrayXXd, CompiledOnUse>;

  Etdrk4Box(const PeriodicDomain& dx, const PeriodicDomain& dy, std::vector<double> diffusion)
      : nx_(dx.points), ny_(dy.points), diffusion_(std::move(diffusion)) {
    kx_ = wavenumbers(dx);
    ky_ = wavenumbers(dy);
    keep_.resize(nx_, ny_);
    k2_.resize(nx_, ny_);
    for (Eigen::Index j = 0; j < ny_; ++j)
      for (Eigen::Index i = 0; i < nx_; ++i) {
        const Eigen::Index mi = i <= nx_ / 2 ? i : nx_ - i, mj = j <= ny_ / 2 ? j : ny_ - j;
        keep_(i, j) = 3 * mi < nx_ && 3 * mj < ny_ ? 1.0 : 0.0;  // the 2/3 rule along each axis
        k2_(i, j) = kx_(i) * kx_(i) + ky_(j) * ky_(j);
      }
    // The Nyquist modes are removed by the mask; their odd-derivative wavenumber is set to 0 so that a
    // derivative of a real field stays real.
    kx_(nx_ / 2) = 0.0;
    ky_(ny_ / 2) = 0.0;
  }

  /// In-place 2-D FFT (forward) of a.
  void fft(Spectrum& a) { transform(a, true); }
  /// In-place inverse 2-D FFT (scaled by 1 / (nx ny)) of a.
  void ifft(Spectrum& a) { transform(a, false); }

  /// The masked spectrum of real values u (nx ny, index i + nx j).
  Spectrum forward(const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& u) {
    Spectrum s = Eigen::Map<const on_use_t<Eigen::ArrayXXd, CompiledOnUse>>(u.data(), nx_, ny_)
                     .template cast<std::complex<double>>();
    fft(s);
    return s * keep_;
  }
  /// The real values of spectrum s.
  Real inverse(Spectrum s) {
    ifft(s);
    return s.real();
  }

  /// The 2/3-rule mask (1 kept, 0 removed), nx x ny.
  const Real& keep() const noexcept { return keep_; }
  /// kx along rows (Nyquist 0) and ky along columns.
  const on_use_t<Eigen::ArrayXd, CompiledOnUse>& kx() const noexcept { return kx_; }
  const on_use_t<Eigen::ArrayXd, CompiledOnUse>& ky() const noexcept { return ky_; }  ///< see kx
  /// kx^2 + ky^2 (Nyquist kept), nx x ny.
  const Real& k2() const noexcept { return k2_; }

  /// One ETDRK4 step of size h of state v (one spectrum per component).
  template <class Nonlinear>
  void step(std::vector<Spectrum>& v, double h, Nonlinear&& n) {
    if (h != h_) coefficients(h);
    const std::size_t c = v.size();
    nv_.resize(c), na_.resize(c), nb_.resize(c), nc_.resize(c), a_.resize(c), b_.resize(c), cc_.resize(c);
    n(v, nv_);
    for (std::size_t q = 0; q < c; ++q) a_[q] = co_[q].e2 * v[q] + co_[q].q * nv_[q];
    n(a_, na_);
    for (std::size_t q = 0; q < c; ++q) b_[q] = co_[q].e2 * v[q] + co_[q].q * na_[q];
    n(b_, nb_);
    for (std::size_t q = 0; q < c; ++q) cc_[q] = co_[q].e2 * a_[q] + co_[q].q * (2.0 * nb_[q] - nv_[q]);
    n(cc_, nc_);
    for (std::size_t q = 0; q < c; ++q)
      v[q] = co_[q].e * v[q] + co_[q].f1 * nv_[q] + 2.0 * co_[q].f2 * (na_[q] + nb_[q]) + co_[q].f3 * nc_[q];
  }

 private:
  struct Coefficients {
    Real e, e2, q, f1, f2, f3;
  };

  static on_use_t<Eigen::ArrayXd, CompiledOnUse> wavenumbers(const PeriodicDomain& d) {
    on_use_t<Eigen::ArrayXd, CompiledOnUse> k(d.points);
    for (Eigen::Index m = 0; m < d.points; ++m)
      k(m) = 2.0 * std::numbers::pi * double(m <= d.points / 2 ? m : m - d.points) / d.length;
    return k;
  }

  void transform(Spectrum& a, bool forward) {
    for (Eigen::Index j = 0; j < ny_; ++j) {
      in_.assign(a.col(j).data(), a.col(j).data() + nx_);
      forward ? fft_.fwd(out_, in_) : fft_.inv(out_, in_);
      for (Eigen::Index i = 0; i < nx_; ++i) a(i, j) = out_[std::size_t(i)];
    }
    in_.resize(std::size_t(ny_));
    for (Eigen::Index i = 0; i < nx_; ++i) {
      for (Eigen::Index j = 0; j < ny_; ++j) in_[std::size_t(j)] = a(i, j);
      forward ? fft_.fwd(out_, in_) : fft_.inv(out_, in_);
      for (Eigen::Index j = 0; j < ny_; ++j) a(i, j) = out_[std::size_t(j)];
    }
  }

  // The phi-functions of Kassam & Trefethen's eq. (2.5)-(2.6) by the mean over 32 points of the unit
  // circle around hL (no cancellation for small |hL|); L is real here, so the real part is kept.
  void coefficients(double h) {
    constexpr int M = 32;
    h_ = h;
    co_.resize(diffusion_.size());
    for (std::size_t c = 0; c < diffusion_.size(); ++c) {
      Coefficients& k = co_[c];
      for (Real* r : {&k.e, &k.e2, &k.q, &k.f1, &k.f2, &k.f3}) r->resize(nx_, ny_);
      for (Eigen::Index j = 0; j < ny_; ++j)
        for (Eigen::Index i = 0; i < nx_; ++i) {
          const double hl = -h * diffusion_[c] * k2_(i, j);
          k.e(i, j) = std::exp(hl);
          k.e2(i, j) = std::exp(hl / 2.0);
          std::complex<double> q = 0.0, f1 = 0.0, f2 = 0.0, f3 = 0.0;
          for (int p = 0; p < M; ++p) {
            const std::complex<double> z = hl + std::polar(1.0, 2.0 * std::numbers::pi * (p + 0.5) / M);
            const std::complex<double> ez = std::exp(z), ez2 = std::exp(z / 2.0), z3 = z * z * z;
            q += (ez2 - 1.0) / z;
            f1 += (-4.0 - z + ez * (4.0 - 3.0 * z + z * z)) / z3;
            f2 += (2.0 + z + ez * (-2.0 + z)) / z3;
            f3 += (-4.0 - 3.0 * z - z * z + ez * (4.0 - z)) / z3;
          }
          k.q(i, j) = h * q.real() / M;
          k.f1(i, j) = h * f1.real() / M;
          k.f2(i, j) = h * f2.real() / M;
          k.f3(i, j) = h * f3.real() / M;
        }
    }
  }

  Eigen::Index nx_, ny_;
  std::vector<double> diffusion_;
  on_use_t<Eigen::ArrayXd, CompiledOnUse> kx_, ky_;
  Real keep_, k2_;
  Eigen::FFT<double> fft_;
  std::vector<std::complex<double>> in_, out_;
  std::vector<Coefficients> co_;
  std::vector<Spectrum> nv_, na_, nb_, nc_, a_, b_, cc_;
  double h_ = -1.0;
};

/// Runs `box` from spectra v to the sample times (as `etdrk4`: equal steps no larger than dt per
/// sampling interval, the same h for every interval after the first) and samples every component.
template <class CompiledOnUse, class Nonlinear>
Simulation2d run_box(Etdrk4Box<CompiledOnUse>& box,
                     std::vector<typename Etdrk4Box<CompiledOnUse>::Spectrum> v, const PeriodicDomain& dx,
                     const PeriodicDomain& dy, const UniformGrid& tg,
                     const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times, double dt,
                     Nonlinear&& n) {
  Simulation2d out;
  out.x = dx.nodes();
  out.y = dy.nodes();
  const Eigen::Index cells = dx.points * dy.points;
  std::vector<on_use_t<Eigen::MatrixXd, CompiledOnUse>> samples(
      v.size(), on_use_t<Eigen::MatrixXd, CompiledOnUse>(cells, tg.size));
  double now = 0.0;
  for (Eigen::Index j = 0; j < tg.size; ++j) {
    const double target = tg[j];
    if (target > now) {
      const double span = j == 0 ? target - now : tg.step;
      const Eigen::Index k = steps_for(span, dt);
      const double h = span / double(k);
      for (Eigen::Index s = 0; s < k; ++s) {
        box.step(v, h, n);
        ++out.steps;
        for (const auto& q : v)
          if (!q.allFinite()) {
            out.status = Status::integration_failure;
            return out;
          }
        out.reached = now + double(s + 1) * h;
      }
      now = target;
    }
    out.reached = now;
    for (std::size_t c = 0; c < v.size(); ++c) {
      const auto r = box.inverse(v[c]);
      samples[c].col(j) = Eigen::Map<const on_use_t<Eigen::VectorXd, CompiledOnUse>>(r.data(), cells);
    }
  }
  out.t = times;
  out.components.assign(samples.begin(), samples.end());
  return out;
}

}  // namespace detail

/// Integrates the lambda-omega reaction-diffusion system `pde` on the periodic box `x` x `y` from
/// u(x, y, 0) = u0, v(x, y, 0) = v0 (nx ny values each, index i + nx j) by ETDRK4 with the diffusion
/// exact, and samples u and v at `times` (uniform, first >= 0) with equal steps no larger than `dt` per
/// sampling interval. The 2/3 rule is applied along both axes (it removes all aliasing of a quadratic
/// product and part of that of the cubic terms, which are small where the fields are resolved). \return
/// components {u, v}, or status integration_failure if the state became non-finite. \throws
/// ctrlkit::invalid_argument on a domain with a non-positive length or an odd number of points or fewer than
/// 8, dt <= 0, initial data of the wrong size or non-finite, non-uniform times, fewer than 2 or before 0,
/// negative or non-finite diffusion, or non-finite beta.
template <class CompiledOnUse = void>
[[nodiscard]] Simulation2d simulate_reaction_diffusion(
    const PeriodicDomain& x, const PeriodicDomain& y,
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& u0,
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& v0,
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times, double dt,
    const ReactionDiffusionPde& pde = {}) {
  constexpr const char* fn = "ctrlkit::identification::pde::simulate_reaction_diffusion";
  const UniformGrid tg = detail::check_solver_2d_input<CompiledOnUse>(fn, x, y, times, dt);
  detail::check_initial_2d<CompiledOnUse>(fn, "u", x.points * y.points, u0);
  detail::check_initial_2d<CompiledOnUse>(fn, "v", x.points * y.points, v0);
  CTRLKIT_REQUIRE(pde.diffusion_u >= 0.0 && std::isfinite(pde.diffusion_u) && pde.diffusion_v >= 0.0 &&
                      std::isfinite(pde.diffusion_v),
                  fn, "diffusion: expected finite values >= 0, got ", pde.diffusion_u, " and ",
                  pde.diffusion_v);
  CTRLKIT_REQUIRE(std::isfinite(pde.beta), fn, "beta: expected a finite value, got ", pde.beta);
  using Box = detail::Etdrk4Box<CompiledOnUse>;
  using Spectrum = typename Box::Spectrum;
  Box box(x, y, {pde.diffusion_u, pde.diffusion_v});
  std::vector<Spectrum> v{box.forward(u0), box.forward(v0)};
  const double beta = pde.beta;
  std::vector<Spectrum> phys(2);
  const auto nonlinear = [&](const std::vector<Spectrum>& s, std::vector<Spectrum>& out) {
    const typename Box::Real u = box.inverse(s[0]), w = box.inverse(s[1]);
    const typename Box::Real a2 = u.square() + w.square(), lambda = 1.0 - a2, omega = -beta * a2;
    phys[0] = (lambda * u - omega * w).template cast<std::complex<double>>();
    phys[1] = (omega * u + lambda * w).template cast<std::complex<double>>();
    for (std::size_t c = 0; c < 2; ++c) {
      box.fft(phys[c]);
      out[c] = phys[c] * box.keep();
    }
  };
  return detail::run_box<CompiledOnUse>(box, std::move(v), x, y, tg, times, dt, nonlinear);
}

/// Integrates the 2-D incompressible Navier-Stokes equations in vorticity form,
/// omega_t = -(u omega_x + v omega_y) + nu lap(omega), (u, v) = (psi_y, -psi_x), lap(psi) = -omega,
/// on the periodic box `x` x `y` from omega(x, y, 0) = omega0 (nx ny values, index i + nx j; its mean
/// is conserved and does not enter psi) by ETDRK4 with the viscous term exact and the 2/3 rule along
/// both axes (the quadratic advection is then alias-free), sampled at `times` as
/// `simulate_reaction_diffusion` does. \return components {omega}, or status integration_failure if
/// the state became non-finite. \throws ctrlkit::invalid_argument on nu < 0 or non-finite, and as
/// `simulate_reaction_diffusion`.
template <class CompiledOnUse = void>
[[nodiscard]] Simulation2d simulate_vorticity(
    const PeriodicDomain& x, const PeriodicDomain& y, double nu,
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& omega0,
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& times, double dt) {
  constexpr const char* fn = "ctrlkit::identification::pde::simulate_vorticity";
  const UniformGrid tg = detail::check_solver_2d_input<CompiledOnUse>(fn, x, y, times, dt);
  detail::check_initial_2d<CompiledOnUse>(fn, "omega", x.points * y.points, omega0);
  CTRLKIT_REQUIRE(nu >= 0.0 && std::isfinite(nu), fn, "nu: expected a finite value >= 0, got ", nu);
  using Box = detail::Etdrk4Box<CompiledOnUse>;
  using Spectrum = typename Box::Spectrum;
  Box box(x, y, {nu});
  const Eigen::Index nx = x.points, ny = y.points;
  // psi = omega / k^2 (mode 0: 0); the velocity and the vorticity gradient by spectral derivatives.
  typename Box::Real inv_k2(nx, ny);
  for (Eigen::Index j = 0; j < ny; ++j)
    for (Eigen::Index i = 0; i < nx; ++i) inv_k2(i, j) = box.k2()(i, j) > 0.0 ? 1.0 / box.k2()(i, j) : 0.0;
  Spectrum ikx(nx, ny), iky(nx, ny);
  for (Eigen::Index j = 0; j < ny; ++j)
    for (Eigen::Index i = 0; i < nx; ++i) {
      ikx(i, j) = std::complex<double>(0.0, box.kx()(i));
      iky(i, j) = std::complex<double>(0.0, box.ky()(j));
    }
  Spectrum product;
  const auto nonlinear = [&](const std::vector<Spectrum>& s, std::vector<Spectrum>& out) {
    const Spectrum psi = s[0] * inv_k2;
    const typename Box::Real u = box.inverse(iky * psi), v = box.inverse(-ikx * psi);
    const typename Box::Real wx = box.inverse(ikx * s[0]), wy = box.inverse(iky * s[0]);
    product = (-(u * wx + v * wy)).template cast<std::complex<double>>();
    box.fft(product);
    out[0] = product * box.keep();
  };
  std::vector<Spectrum> v{box.forward(omega0)};
  return detail::run_box<CompiledOnUse>(box, std::move(v), x, y, tg, times, dt, nonlinear);
}

}  // namespace ctrlkit::identification::pde
