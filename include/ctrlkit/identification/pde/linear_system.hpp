// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `build_linear_system`: the regression u_t = Theta(u) xi of PDE-FIND at the sampled grid points
/// (derivatives, then the library's terms), as a real least-squares problem; `build_linear_system_2d`
/// the same for fields u(x, y, t).

#include <algorithm>
#include <complex>
#include <cstdint>
#include <numeric>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/identification/pde/derivative.hpp>
#include <ctrlkit/identification/pde/field.hpp>
#include <ctrlkit/identification/pde/library.hpp>
#include <ctrlkit/identification/sindy/optimizers/normal_equations.hpp>

namespace ctrlkit::identification::pde {

/// How the linear system is sampled.
struct SystemOptions {
  Differentiation time{};   ///< scheme of u_t
  Differentiation space{};  ///< scheme of u_x, u_xx, ...
  /// 0: every grid point whose derivatives the schemes compute (the interior region); otherwise a
  /// uniformly random subset of that many distinct points of that region (PDE-FIND's subsampling of
  /// large grids), drawn with std::mt19937_64{seed}.
  Eigen::Index samples = 0;
  std::uint64_t seed = 0;  ///< seed of the subsample
};

/// The regression Theta xi = u_t at N points. For real fields theta is N x p and rhs N x C (one column
/// per field). For complex fields (complex xi) the system is stacked into real arithmetic, exactly:
/// theta = [Re Theta, -Im Theta; Im Theta, Re Theta] (2N x 2p), rhs = [Re u_t; Im u_t] (2N x C), and
/// the unknowns are [Re xi; Im xi] (rows 0..N-1 are the real parts at the points, N..2N-1 the
/// imaginary parts).
struct LinearSystem {
  Eigen::MatrixXd theta;              ///< N x p, or 2N x 2p (complex)
  Eigen::MatrixXd rhs;                ///< N x C, or 2N x C (complex)
  std::vector<LibraryTerm> terms;     ///< the p terms
  std::vector<std::string> targets;   ///< "u_t", ...
  bool is_complex = false;            ///< stacked complex system
  std::vector<Eigen::Index> x_index;  ///< x node of each point (N)
  std::vector<Eigen::Index> t_index;  ///< t node of each point (N)
  std::vector<Eigen::Index> y_index;  ///< y node of each point (N; 2-D systems only, else empty)
  /// Number of sample points N.
  [[nodiscard]] Eigen::Index points() const noexcept { return Eigen::Index(x_index.size()); }
  /// Number of terms p.
  [[nodiscard]] int features() const noexcept { return int(terms.size()); }
};

namespace detail {

/// Fills s.theta, s.rhs and s.targets at the points s.x_index, s.t_index of the region [xb, xb + lx) x
/// [tb, tb + lt), in the scalar S of the fields (double, or std::complex<double> for complex fields).
template <class S>
void fill_system(const FieldData& u, const LibrarySpec& spec, const SystemOptions& opt, Eigen::Index xb,
                 Eigen::Index lx, Eigen::Index tb, Eigen::Index lt, LinearSystem& s) {
  using Values = Eigen::Array<S, Eigen::Dynamic, 1>;
  constexpr bool is_complex = !std::is_same_v<S, double>;
  const int c = u.components(), d = spec.derivative_order, p = s.features();
  const Eigen::Index n = s.points();
  // The values at the points of a matrix whose node (xb, tb) of the region sits at (r0, c0).
  const auto gather_part = [&](const on_use_t<Eigen::MatrixXd, S>& m, Eigen::Index r0, Eigen::Index c0) {
    on_use_t<Eigen::ArrayXd, S> v(n);
    for (Eigen::Index k = 0; k < n; ++k)
      v(k) = m(r0 + s.x_index[std::size_t(k)] - xb, c0 + s.t_index[std::size_t(k)] - tb);
    return v;
  };
  // Applies `value_of(part matrix)` to the real (and imaginary) part of field i and gathers.
  const auto gather = [&](int i, const auto& value_of, Eigen::Index r0, Eigen::Index c0) {
    Values v(n);
    if constexpr (is_complex) {
      v.real() = gather_part(value_of(u.real(i)), r0, c0);
      v.imag() = gather_part(value_of(u.imag(i)), r0, c0);
    } else {
      v = gather_part(value_of(u.real(i)), r0, c0);
    }
    return v;
  };
  std::vector<Values> factor, dt;
  std::vector<std::vector<Values>> dx(static_cast<std::size_t>(c));
  for (int i = 0; i < c; ++i) {
    factor.push_back(gather(
        i, [](const on_use_t<Eigen::MatrixXd, S>& f) -> const on_use_t<Eigen::MatrixXd, S>& { return f; }, xb,
        tb));
    dt.push_back(gather(
        i,
        [&](const on_use_t<Eigen::MatrixXd, S>& f) {
          return derivative<on_use_t<void, S>>(f, Axis::t, 1, u.t().step, opt.time, tb, tb + lt);
        },
        xb, 0));
    dx[std::size_t(i)].resize(static_cast<std::size_t>(d + 1));
    for (int order = 1; order <= d; ++order)
      dx[std::size_t(i)][std::size_t(order)] = gather(
          i,
          [&](const on_use_t<Eigen::MatrixXd, S>& f) {
            return derivative<on_use_t<void, S>>(f, Axis::x, order, u.x().step, opt.space, xb, xb + lx);
          },
          0, tb);
  }
  // Factors after the fields: |u|^2 of complex fields, then the known functions of x.
  if constexpr (is_complex)
    if (spec.abs_squared)
      for (int i = 0; i < c; ++i) factor.push_back(factor[std::size_t(i)].abs2().template cast<S>());
  for (const KnownFactor& k : spec.known) {
    Values v(n);
    for (Eigen::Index q = 0; q < n; ++q) v(q) = S(k.values(s.x_index[std::size_t(q)]));
    factor.push_back(std::move(v));
  }

  s.theta.resize(is_complex ? 2 * n : n, is_complex ? 2 * p : p);
  s.rhs.resize(s.theta.rows(), c);
  Values value(n);
  for (int j = 0; j < p; ++j) {
    const LibraryTerm& t = s.terms[std::size_t(j)];
    value.setOnes();
    for (std::size_t f = 0; f < t.powers.size(); ++f)
      for (int k = 0; k < t.powers[f]; ++k) value *= factor[f];
    if (t.derivative_field >= 0)
      value *= dx[std::size_t(t.derivative_field)][std::size_t(t.derivative_order)];
    if constexpr (is_complex) {
      s.theta.col(j).head(n) = value.real().matrix();
      s.theta.col(j).tail(n) = value.imag().matrix();
      s.theta.col(p + j).head(n) = -value.imag().matrix();
      s.theta.col(p + j).tail(n) = value.real().matrix();
    } else {
      s.theta.col(j) = value.matrix();
    }
  }
  for (int i = 0; i < c; ++i) {
    s.targets.push_back(u.name(i) + "_t");
    if constexpr (is_complex) {
      s.rhs.col(i).head(n) = dt[std::size_t(i)].real().matrix();
      s.rhs.col(i).tail(n) = dt[std::size_t(i)].imag().matrix();
    } else {
      s.rhs.col(i) = dt[std::size_t(i)].matrix();
    }
  }
}

}  // namespace detail

/// Builds the system: u_t by `opt.time`, the spatial derivatives by `opt.space` (orders up to
/// spec.derivative_order), on the region of points both schemes compute (margins at each end, see
/// `Differentiation::margin`), optionally subsampled, then the library's terms at those points.
/// \throws ctrlkit::invalid_argument as `derivative` and `library_terms` do, if the region is empty,
/// if `samples` exceeds the region's size or is negative, or if the library has more terms than there
/// are points (the regression would be underdetermined).
template <class CompiledOnUse = void>
[[nodiscard]] LinearSystem build_linear_system(const FieldData& u, const LibrarySpec& spec,
                                               const SystemOptions& opt = {}) {
  constexpr const char* fn = "ctrlkit::identification::pde::build_linear_system";
  LinearSystem s;
  s.terms = library_terms<CompiledOnUse>(u, spec);
  s.is_complex = u.is_complex();
  const int d = spec.derivative_order, p = int(s.terms.size());
  const Eigen::Index nx = u.x().size, nt = u.t().size;
  const Eigen::Index mx = d > 0 ? opt.space.margin(d) : 0, mt = opt.time.margin(1);
  const Eigen::Index xb = mx, xe = nx - mx, tb = mt, te = nt - mt;
  CTRLKIT_REQUIRE(xe > xb && te > tb, fn, "no grid point left after the derivative margins (", mx,
                  " x nodes and ", mt, " t nodes at each end) of a ", nx, "x", nt, " grid");
  const Eigen::Index lx = xe - xb, region = lx * (te - tb);
  CTRLKIT_REQUIRE(opt.samples >= 0 && opt.samples <= region, fn, "samples must be in [0, ", region,
                  "] (points of the region), got ", opt.samples);

  // Sample points, as flat indices k = (i - xb) + lx (j - tb) of the region.
  std::vector<Eigen::Index> flat;
  if (opt.samples == 0) {
    flat.resize(static_cast<std::size_t>(region));
    std::iota(flat.begin(), flat.end(), Eigen::Index(0));
  } else {
    std::vector<Eigen::Index> all(static_cast<std::size_t>(region));
    std::iota(all.begin(), all.end(), Eigen::Index(0));
    std::mt19937_64 gen(opt.seed);
    for (Eigen::Index k = 0; k < opt.samples; ++k) {  // partial Fisher-Yates
      std::uniform_int_distribution<Eigen::Index> pick(k, region - 1);
      std::swap(all[std::size_t(k)], all[std::size_t(pick(gen))]);
    }
    flat.assign(all.begin(), all.begin() + opt.samples);
    std::sort(flat.begin(), flat.end());
  }
  const Eigen::Index n = Eigen::Index(flat.size());
  CTRLKIT_REQUIRE(n >= p, fn, "the library has ", p, " terms but there are only ", n,
                  " sample points: the regression is underdetermined");
  s.x_index.resize(static_cast<std::size_t>(n));
  s.t_index.resize(static_cast<std::size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) {
    s.x_index[std::size_t(k)] = xb + flat[std::size_t(k)] % lx;
    s.t_index[std::size_t(k)] = tb + flat[std::size_t(k)] / lx;
  }

  if (s.is_complex)
    detail::fill_system<std::complex<double>>(u, spec, opt, xb, lx, tb, te - tb, s);
  else
    detail::fill_system<double>(u, spec, opt, xb, lx, tb, te - tb, s);
  return s;
}

/// The Gram statistics Theta^T Theta, Theta^T u_t of the system's rows (all points, or the points
/// `subset` of 0..N-1: for a complex system both the real and imaginary rows of each point), for
/// SINDy's optimizers (`sindy::Stlsq`, ...).
template <class CompiledOnUse = void>
[[nodiscard]] sindy::NormalEquations normal_equations(const LinearSystem& s,
                                                      const std::vector<Eigen::Index>* subset = nullptr) {
  sindy::NormalEquations ne(int(s.theta.cols()), int(s.rhs.cols()));
  if (subset == nullptr) {
    ne.add(s.theta, s.rhs);
    return ne;
  }
  // Unit weights on the subset's rows, zero elsewhere: no copy of Theta.
  const Eigen::Index n = s.points();
  on_use_t<Eigen::VectorXd, CompiledOnUse> w = on_use_t<Eigen::VectorXd, CompiledOnUse>::Zero(s.theta.rows());
  for (const Eigen::Index q : *subset) {
    CTRLKIT_ASSERT(q >= 0 && q < n, "pde::normal_equations: point index out of range");
    w(q) = 1.0;
    if (s.is_complex) w(n + q) = 1.0;
  }
  ne.add_weighted(s.theta, s.rhs, w);
  return ne;
}

/// The 2-D system u_t = Theta(u) xi at the points of the region every scheme computes (the margins of
/// `opt.space` along x and y and of `opt.time` along t removed), or a random subset of `opt.samples` of
/// them (Table 1 of PDE-FIND subsamples its 2-D rows). Mixed derivatives are taken one axis after the
/// other (u_xy: along x, then along y), lap(u) = u_xx + u_yy. Every derivative a term needs is computed
/// on the whole grid once ((nx ny) x nt doubles each), then gathered at the points. The returned system
/// is real (theta N x p, rhs N x C) with x_index, y_index and t_index set, and serves `identify`.
/// \throws ctrlkit::invalid_argument as `derivative_2d` and `library_terms_2d` do, if the region is
/// empty, if `samples` is negative or exceeds the region's size, or if the library has more terms than
/// there are points.
template <class CompiledOnUse = void>
[[nodiscard]] LinearSystem build_linear_system_2d(const FieldData2d& u, const LibrarySpec2d& spec,
                                                  const SystemOptions& opt = {}) {
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;
  constexpr const char* fn = "ctrlkit::identification::pde::build_linear_system_2d";
  LinearSystem s;
  s.terms = library_terms_2d<CompiledOnUse>(u, spec);
  const int d = spec.derivative_order, p = int(s.terms.size()), c = u.components();
  const Eigen::Index nx = u.x().size, ny = u.y().size, nt = u.t().size;
  const Eigen::Index ms = d > 0 ? opt.space.margin(d) : 0, mt = opt.time.margin(1);
  const Eigen::Index lx = nx - 2 * ms, ly = ny - 2 * ms, lt = nt - 2 * mt;
  CTRLKIT_REQUIRE(lx > 0 && ly > 0 && lt > 0, fn, "no grid point left after the derivative margins (", ms,
                  " x and y nodes and ", mt, " t nodes at each end) of a ", nx, "x", ny, "x", nt, " grid");
  const Eigen::Index region = lx * ly * lt;
  CTRLKIT_REQUIRE(opt.samples >= 0 && opt.samples <= region, fn, "samples must be in [0, ", region,
                  "] (points of the region), got ", opt.samples);
  std::vector<Eigen::Index> flat;
  if (opt.samples == 0) {
    flat.resize(static_cast<std::size_t>(region));
    std::iota(flat.begin(), flat.end(), Eigen::Index(0));
  } else {
    // Floyd's algorithm: a uniform subset of distinct points with a region-sized byte mask, not a
    // shuffled region-sized index list (8x the memory on a 2-D grid).
    std::mt19937_64 gen(opt.seed);
    std::vector<Eigen::Index> chosen;
    chosen.reserve(static_cast<std::size_t>(opt.samples));
    std::vector<char> taken(static_cast<std::size_t>(region), 0);
    for (Eigen::Index k = region - opt.samples; k < region; ++k) {
      std::uniform_int_distribution<Eigen::Index> pick(0, k);
      Eigen::Index q = pick(gen);
      if (taken[std::size_t(q)]) q = k;
      taken[std::size_t(q)] = 1;
      chosen.push_back(q);
    }
    std::sort(chosen.begin(), chosen.end());
    flat = std::move(chosen);
  }
  const Eigen::Index n = Eigen::Index(flat.size());
  CTRLKIT_REQUIRE(n >= p, fn, "the library has ", p, " terms but there are only ", n,
                  " sample points: the regression is underdetermined");
  s.x_index.resize(static_cast<std::size_t>(n));
  s.y_index.resize(static_cast<std::size_t>(n));
  s.t_index.resize(static_cast<std::size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index q = flat[std::size_t(k)];
    s.x_index[std::size_t(k)] = ms + q % lx;
    s.y_index[std::size_t(k)] = ms + (q / lx) % ly;
    s.t_index[std::size_t(k)] = mt + q / (lx * ly);
  }
  const auto gather = [&](const Matrix& m, Eigen::Index c0) {
    Eigen::ArrayXd v(n);
    for (Eigen::Index k = 0; k < n; ++k)
      v(k) = m(s.x_index[std::size_t(k)] + nx * s.y_index[std::size_t(k)], s.t_index[std::size_t(k)] - c0);
    return v;
  };
  // Derivatives, each once: key (field, order along x, order along y); lap as the sum.
  std::vector<Eigen::ArrayXd> factor;
  for (int i = 0; i < c; ++i) factor.push_back(gather(u.field(i), 0));
  for (const KnownField2d& k : spec.known) factor.push_back(gather(k.values, 0));
  std::vector<std::vector<Eigen::ArrayXd>> dvals(static_cast<std::size_t>(c),
                                                 std::vector<Eigen::ArrayXd>(25));  // index 5 ox + oy
  const auto partial = [&](int field, int ox, int oy) -> const Eigen::ArrayXd& {
    Eigen::ArrayXd& slot = dvals[std::size_t(field)][std::size_t(5 * ox + oy)];
    if (slot.size() == 0) {
      Matrix m = u.field(field);
      if (ox > 0) m = derivative_2d<CompiledOnUse>(m, nx, ny, Axis2d::x, ox, u.x().step, opt.space);
      if (oy > 0) m = derivative_2d<CompiledOnUse>(m, nx, ny, Axis2d::y, oy, u.y().step, opt.space);
      slot = gather(m, 0);
    }
    return slot;
  };
  s.theta.resize(n, p);
  Eigen::ArrayXd value(n);
  for (int j = 0; j < p; ++j) {
    const LibraryTerm& t = s.terms[std::size_t(j)];
    value.setOnes();
    for (std::size_t f = 0; f < t.powers.size(); ++f)
      for (int k = 0; k < t.powers[f]; ++k) value *= factor[f];
    if (t.derivative_field >= 0) {
      if (t.y_order < 0)
        value *= partial(t.derivative_field, 2, 0) + partial(t.derivative_field, 0, 2);
      else
        value *= partial(t.derivative_field, t.derivative_order - t.y_order, t.y_order);
    }
    s.theta.col(j) = value.matrix();
  }
  s.rhs.resize(n, c);
  for (int i = 0; i < c; ++i) {
    const Matrix ut = derivative<CompiledOnUse>(u.field(i), Axis::t, 1, u.t().step, opt.time, mt, nt - mt);
    s.rhs.col(i) = gather(ut, mt).matrix();
    s.targets.push_back(u.name(i) + "_t");
  }
  return s;
}

}  // namespace ctrlkit::identification::pde
