// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `build_weak_system`: the weak form of PDE-FIND in 1-D. The PDE u_t = sum_j xi_j d_x^k_j g_j(u) is
/// integrated against test functions on space-time windows and every derivative is moved onto the test
/// function by parts, so that the regression rows are quadratures of the (noisy) field itself.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <iterator>
#include <numeric>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/identification/pde/field.hpp>
#include <ctrlkit/identification/pde/library.hpp>
#include <ctrlkit/identification/pde/linear_system.hpp>

namespace ctrlkit::identification::pde {

/// Where the windows of the weak form are centred.
enum class WindowPlacement {
  uniform,  ///< a regular grid of centres spread over the admissible centres
  random,   ///< distinct centres drawn uniformly from the admissible centres
};

/// Options of `build_weak_system`. A window is 2 half_width_x + 1 by 2 half_width_t + 1 grid points;
/// its test function is phi(x, t) = (1 - s_x^2)^power_x (1 - s_t^2)^power_t with s_x, s_t in [-1, 1]
/// the window's scaled coordinates.
struct WeakFormOptions {
  Eigen::Index windows = 1000;     ///< number of windows (uniform: the nearest nx' x nt' grid of centres)
  Eigen::Index half_width_x = 20;  ///< half-width of a window along x, in grid points (>= 2)
  Eigen::Index half_width_t = 10;  ///< half-width of a window along t, in grid points (>= 2)
  int power_x = 8;                 ///< p: > the library's derivative order, so the boundary terms vanish
  int power_t = 4;                 ///< q: > 1 (u_t is moved onto phi once)
  WindowPlacement placement = WindowPlacement::uniform;  ///< how the centres are placed
  std::uint64_t seed = 0;                                ///< seed of random placement (std::mt19937_64)
};

/// d^order/ds^order (1 - s^2)^power at s in [-1, 1], in closed form: Leibniz's rule on
/// (1 - s)^power (1 + s)^power (the polynomial is exact; no expansion in powers of s, whose
/// binomial coefficients would cancel near s = +-1). 0 for order > 2 power.
template <class CompiledOnUse = void>
[[nodiscard]] double test_function(double s, int power, int order) {
  const auto falling = [](int n, int j) {  // n (n - 1) ... (n - j + 1)
    double f = 1.0;
    for (int i = 0; i < j; ++i) f *= double(n - i);
    return f;
  };
  double sum = 0.0, binom = 1.0;  // binom = C(order, j)
  for (int j = 0; j <= order; ++j) {
    if (j <= power && order - j <= power)
      sum += binom * ((j % 2 == 0) ? 1.0 : -1.0) * falling(power, j) * std::pow(1.0 - s, power - j) *
             falling(power, order - j) * std::pow(1.0 + s, power - order + j);
    binom = binom * double(order - j) / double(j + 1);
  }
  return sum;
}

/// Trapezoidal weights w_i (i = 0..2 half_width) of the order-th derivative of the test function
/// phi(x) = (1 - ((x - x_c) / H)^2)^power, H = half_width step, on the 2 half_width + 1 grid nodes
/// x_c + (i - half_width) step of a window: sum_i w_i f_i approximates int phi^(order)(x) f(x) dx.
/// \throws ctrlkit::invalid_argument if half_width < 1, step <= 0, power < 1 or order < 0.
template <class CompiledOnUse = void>
[[nodiscard]] on_use_t<Eigen::VectorXd, CompiledOnUse> test_function_weights(Eigen::Index half_width,
                                                                             double step, int power,
                                                                             int order) {
  constexpr const char* fn = "ctrlkit::identification::pde::test_function_weights";
  CTRLKIT_REQUIRE(half_width >= 1, fn, "half_width: expected >= 1, got ", half_width);
  CTRLKIT_REQUIRE(step > 0.0 && std::isfinite(step), fn, "step: expected > 0, got ", step);
  CTRLKIT_REQUIRE(power >= 1 && order >= 0, fn, "power and order: expected >= 1 and >= 0, got ", power,
                  " and ", order);
  const Eigen::Index n = 2 * half_width + 1;
  const double scale = std::pow(double(half_width) * step, -order);  // d/dx = (1 / H) d/ds
  on_use_t<Eigen::VectorXd, CompiledOnUse> w(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double s = double(i - half_width) / double(half_width);
    w(i) = (i == 0 || i == n - 1 ? 0.5 : 1.0) * step * scale * test_function<CompiledOnUse>(s, power, order);
  }
  return w;
}

namespace detail {

/// The weak-form system's terms and rows (scalar S of the fields: double, or std::complex<double>).
/// `monomial[j]` is the index in `mono` of term j's monomial, `order[j]` its outer derivative and
/// `scale[j]` its factor (term j = scale d_x^order m).
template <class S>
void fill_weak_system(const FieldData& u, const LibrarySpec& spec, const WeakFormOptions& opt,
                      const std::vector<LibraryTerm>& mono, const std::vector<int>& monomial,
                      const std::vector<int>& order, const std::vector<double>& scale, LinearSystem& s) {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  constexpr bool is_complex = !std::is_same_v<S, double>;
  const int c = u.components(), d = spec.derivative_order, p = s.features();
  const Eigen::Index nx = u.x().size, nt = u.t().size, k_count = s.points();
  const Eigen::Index hx = opt.half_width_x, ht = opt.half_width_t;
  // Row scale: phi is normalised to int phi = 1, so a row is a weighted local mean of the PDE, and
  // multiplied by sqrt(nx nt / K), so that K windows weigh as the nx nt points of the strong form: the
  // normalised coefficients that TrainSTRidge thresholds (xi_j ||Theta_j||) and its residuals then
  // have the strong form's scale on the same grid, and its default tolerance and L0 penalty keep
  // their meaning (unscaled, the residual of K ~ 1000 rows is too small beside 0.001 cond(Theta)).
  on_use_t<Eigen::VectorXd, S> wt0 = test_function_weights<S>(ht, u.t().step, opt.power_t, 0);
  const double zt = wt0.sum() / std::sqrt(double(nx) * double(nt) / double(k_count)),
               zx = test_function_weights<S>(hx, u.x().step, opt.power_x, 0).sum();
  const Vec at0 = (wt0 / zt).template cast<S>();
  // int phi u_t = -int phi_t u.
  const Vec at1 = (-test_function_weights<S>(ht, u.t().step, opt.power_t, 1) / zt).template cast<S>();
  std::vector<Vec> ax;  // (-1)^k d_x^k phi: int phi d_x^k g = (-1)^k int (d_x^k phi) g
  for (int k = 0; k <= d; ++k)
    ax.push_back(((k % 2 == 0 ? 1.0 : -1.0) / zx * test_function_weights<S>(hx, u.x().step, opt.power_x, k))
                     .template cast<S>());

  s.theta.resize(is_complex ? 2 * k_count : k_count, is_complex ? 2 * p : p);
  s.rhs.resize(s.theta.rows(), c);
  const auto put = [&](Eigen::MatrixXd& m, Eigen::Index row, Eigen::Index col, Eigen::Index cols, S v) {
    if constexpr (is_complex) {
      m(row, col) = v.real();
      m(k_count + row, col) = v.imag();
      if (cols > 0) {  // the coefficient's imaginary part: [-Im; Re]
        m(row, cols + col) = -v.imag();
        m(k_count + row, cols + col) = v.real();
      }
    } else {
      (void)cols;
      m(row, col) = v;
    }
  };
  // Windows grouped by their t centre: the integral along t of each monomial is taken once per
  // distinct t centre for every x node (one product nx x (2 ht + 1) times a vector), then each
  // window of that group is a dot product along x.
  std::vector<Eigen::Index> by_t(static_cast<std::size_t>(k_count));
  std::iota(by_t.begin(), by_t.end(), Eigen::Index(0));
  std::stable_sort(by_t.begin(), by_t.end(), [&](Eigen::Index a, Eigen::Index b) {
    return s.t_index[std::size_t(a)] < s.t_index[std::size_t(b)];
  });
  // The factors (fields, |u|^2, known functions of x) and monomials are formed on the slab of the
  // group's 2 ht + 1 times only, so the memory is O(nx ht) per factor, not O(nx nt).
  const Eigen::Index lt = 2 * ht + 1;
  std::vector<Mat> factor;
  std::vector<Vec> gt(mono.size()), ut(static_cast<std::size_t>(c));
  Mat slab(nx, lt);
  for (std::size_t q = 0; q < by_t.size();) {
    const Eigen::Index j0 = s.t_index[std::size_t(by_t[q])] - ht;
    factor.clear();
    for (int i = 0; i < c; ++i) {
      if constexpr (is_complex) {
        slab.real() = u.real(i).middleCols(j0, lt);
        slab.imag() = u.imag(i).middleCols(j0, lt);
      } else {
        slab = u.real(i).middleCols(j0, lt);
      }
      factor.push_back(slab);
      ut[std::size_t(i)].noalias() = slab * at1;
    }
    if constexpr (is_complex)
      if (spec.abs_squared)
        for (int i = 0; i < c; ++i) factor.push_back(factor[std::size_t(i)].cwiseAbs2().template cast<S>());
    for (const KnownFactor& k : spec.known) factor.push_back(k.values.template cast<S>().replicate(1, lt));
    for (std::size_t m = 0; m < mono.size(); ++m) {
      slab.setOnes();
      for (std::size_t f = 0; f < mono[m].powers.size(); ++f)
        for (int k = 0; k < mono[m].powers[f]; ++k) slab.array() *= factor[f].array();
      gt[m].noalias() = slab * at0;
    }
    for (; q < by_t.size() && s.t_index[std::size_t(by_t[q])] - ht == j0; ++q) {
      const Eigen::Index w = by_t[q], i0 = s.x_index[std::size_t(w)] - hx;
      for (int j = 0; j < p; ++j)
        put(s.theta, w, j, p,
            S(scale[std::size_t(j)]) *
                ax[std::size_t(order[std::size_t(j)])].dot(
                    gt[std::size_t(monomial[std::size_t(j)])].segment(i0, 2 * hx + 1)));
      for (int i = 0; i < c; ++i) put(s.rhs, w, i, 0, ax[0].dot(ut[std::size_t(i)].segment(i0, 2 * hx + 1)));
    }
  }
  for (int i = 0; i < c; ++i) s.targets.push_back(u.name(i) + "_t");
}

}  // namespace detail

/// Builds the weak-form regression of PDE-FIND (after Reinbold, Gurevich & Grigoriev 2020 and
/// Messenger & Bortz 2021, "weak SINDy for PDEs"). On each window W (2 half_width_x + 1 by
/// 2 half_width_t + 1 grid points, centred at a grid node) with test function phi, normalised to
/// int phi = 1, the PDE u_t = sum_j xi_j d_x^k_j g_j(u) becomes, by parts (phi vanishes at the
/// window's edges with its derivatives below power_x along x and below power_t along t),
///   -int_W phi_t u = sum_j xi_j (-1)^k_j int_W (d_x^k_j phi) g_j(u),
/// one row per window, each integral by the trapezoidal rule on the grid (separable: along t, then x).
/// Cost O(M (T nx (2 half_width_t + 1) + K (2 half_width_x + 1))) for M monomials, K windows and T
/// distinct window centres in t.
///
/// The library is that of `spec` written as derivatives of monomials: every d_x^k m with m a
/// monomial of `library_terms` (degree <= spec.degree, with |u|^2 and the known factors) and
/// k = 0..spec.derivative_order (k = 0 only for m = 1). Names follow the strong library where the
/// term is one of its terms: k = 0 is m ("u^2", "|u|^2 u", "V u"); m = u gives u_x, u_xx, ...; k = 1
/// and m = u^n is scaled by 1/n and named "u^(n-1) u_x" ((u^2/2)_x = u u_x, (u^3/3)_x = u^2 u_x);
/// the others are named "(m)_x..." ("(u^2)_xx" = 2 u u_xx + 2 u_x^2, "(V u)_x", "(u v)_x") and have
/// `LibraryTerm::outer_order` = k. So `identify`, `PdeModel::equation` and `relative_errors` read
/// the weak fit as the strong one. Strong terms that are not derivatives of a monomial (u u_xx, u_x^2)
/// are not in the weak library.
///
/// Complex fields: the same stacked real/imaginary layout as `build_linear_system` (rows 0..K-1 the
/// real parts of the K windows, K..2K-1 the imaginary parts). The system's points are the window
/// centres (`x_index`, `t_index`).
/// \throws ctrlkit::invalid_argument (message "ctrlkit::identification::pde::build_weak_system: <what>:
/// expected ..., got ...") on a window larger than the grid, a half-width < 2, a power_x not above
/// spec.derivative_order or a power_t < 2, a window count < 1 (random: more than the admissible
/// centres), fewer windows than terms, and as `library_terms` does. Non-finite data cannot reach it:
/// `FieldData` rejects it.
template <class CompiledOnUse = void>
[[nodiscard]] LinearSystem build_weak_system(const FieldData& u, const LibrarySpec& spec,
                                             const WeakFormOptions& opt = {}) {
  constexpr const char* fn = "ctrlkit::identification::pde::build_weak_system";
  const Eigen::Index nx = u.x().size, nt = u.t().size, hx = opt.half_width_x, ht = opt.half_width_t;
  CTRLKIT_REQUIRE(hx >= 2 && ht >= 2, fn, "half-widths: expected >= 2 points each, got ", hx, " (x) and ", ht,
                  " (t)");
  CTRLKIT_REQUIRE(2 * hx + 1 <= nx, fn, "window larger than the grid: expected 2 half_width_x + 1 <= ", nx,
                  " x points, got ", 2 * hx + 1);
  CTRLKIT_REQUIRE(2 * ht + 1 <= nt, fn, "window larger than the grid: expected 2 half_width_t + 1 <= ", nt,
                  " t points, got ", 2 * ht + 1);
  CTRLKIT_REQUIRE(
      opt.power_x > spec.derivative_order, fn,
      "power_x too small for the derivative order (the boundary terms would not vanish): expected > ",
      spec.derivative_order, ", got ", opt.power_x);
  CTRLKIT_REQUIRE(opt.power_t > 1, fn,
                  "power_t too small for u_t (the boundary terms would not vanish): expected > 1, got ",
                  opt.power_t);
  CTRLKIT_REQUIRE(opt.windows >= 1, fn, "windows: expected >= 1, got ", opt.windows);

  // The monomials m, ordered and named as the strong library's terms without derivative.
  LibrarySpec mspec = spec;
  mspec.derivative_order = 0;
  const std::vector<LibraryTerm> mono = library_terms<CompiledOnUse>(u, mspec);
  LinearSystem s;
  s.is_complex = u.is_complex();
  std::vector<int> monomial, order;
  std::vector<double> scale;
  const int c = u.components();
  for (std::size_t m = 0; m < mono.size(); ++m) {
    const std::vector<int>& pw = mono[m].powers;
    const int degree = std::accumulate(pw.begin(), pw.end(), 0);
    int single = -1;  // the field f if m = u_f^n alone
    for (int f = 0; f < c; ++f)
      if (pw[std::size_t(f)] == degree && degree > 0) single = f;
    for (int k = 0; k <= (degree == 0 ? 0 : spec.derivative_order); ++k) {
      LibraryTerm t = mono[m];
      double sc = 1.0;
      if (k > 0 && single >= 0 && degree == 1) {  // d_x^k u = u_x..
        t = LibraryTerm{std::vector<int>(pw.size(), 0), single, k,
                        detail::derivative_name(u.name(single), k)};
      } else if (k == 1 && single >= 0) {  // (u^n / n)_x = u^(n-1) u_x
        t.powers[std::size_t(single)] = degree - 1;
        t.derivative_field = single;
        t.derivative_order = 1;
        t.name = u.name(single) + detail::power_suffix(degree - 1) + " " +
                 detail::derivative_name(u.name(single), 1);
        sc = 1.0 / double(degree);
      } else if (k > 0) {
        t.outer_order = k;
        t.name = "(" + mono[m].name + ")_" + std::string(std::size_t(k), 'x');
      }
      s.terms.push_back(std::move(t));
      monomial.push_back(int(m));
      order.push_back(k);
      scale.push_back(sc);
    }
  }

  // Window centres: the nodes whose window lies inside the grid.
  const Eigen::Index lx = nx - 2 * hx, lt = nt - 2 * ht;
  if (opt.placement == WindowPlacement::uniform) {
    const double ratio = double(lx) / double(lt);
    const Eigen::Index mx =
        std::clamp<Eigen::Index>(Eigen::Index(std::lround(std::sqrt(double(opt.windows) * ratio))), 1, lx);
    const Eigen::Index mt =
        std::clamp<Eigen::Index>(Eigen::Index(std::lround(double(opt.windows) / double(mx))), 1, lt);
    const auto spread = [](Eigen::Index a, Eigen::Index m, Eigen::Index l, Eigen::Index h) {
      return h +
             (m == 1 ? (l - 1) / 2 : Eigen::Index(std::lround(double(a) * double(l - 1) / double(m - 1))));
    };
    for (Eigen::Index b = 0; b < mt; ++b)
      for (Eigen::Index a = 0; a < mx; ++a) {
        s.x_index.push_back(spread(a, mx, lx, hx));
        s.t_index.push_back(spread(b, mt, lt, ht));
      }
  } else {
    CTRLKIT_REQUIRE(opt.windows <= lx * lt, fn, "windows: expected at most ", lx * lt,
                    " (the centres whose window fits the grid), got ", opt.windows);
    std::vector<Eigen::Index> all(static_cast<std::size_t>(lx * lt)), pick;
    std::iota(all.begin(), all.end(), Eigen::Index(0));
    std::mt19937_64 gen(opt.seed);
    std::sample(all.begin(), all.end(), std::back_inserter(pick), opt.windows, gen);
    for (const Eigen::Index q : pick) {
      s.x_index.push_back(hx + q % lx);
      s.t_index.push_back(ht + q / lx);
    }
  }
  CTRLKIT_REQUIRE(s.points() >= s.features(), fn, "windows: expected at least the library's ", s.features(),
                  " terms (else the regression is underdetermined), got ", s.points());

  if (s.is_complex)
    detail::fill_weak_system<std::complex<double>>(u, spec, opt, mono, monomial, order, scale, s);
  else
    detail::fill_weak_system<double>(u, spec, opt, mono, monomial, order, scale, s);
  return s;
}

}  // namespace ctrlkit::identification::pde
