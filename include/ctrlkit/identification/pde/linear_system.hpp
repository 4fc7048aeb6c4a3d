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

/// Points of the system evaluated per block of times: about this many grid points (all x, or all x
/// and y, times a few times) at once, so that no derivative is held on more than a block of the grid.
inline constexpr Eigen::Index system_block_points = 4096;

/// d u / dt of the rows of `f` (one column per time) at the times [ta, tb) of a region [t0, t1), block
/// by block: the local schemes (finite differences, polynomial) differentiate only the columns a
/// block's stencils reach, with the same arithmetic as on the whole grid (the same weights, summed in
/// the same order, and the same one-sided stencils at the grid's ends); the spectral scheme needs whole
/// lines, so it differentiates the region once.
template <class CompiledOnUse = void>
class TimeDerivative {
 public:
  using Matrix = on_use_t<Eigen::MatrixXd, CompiledOnUse>;

  /// For the region [t0, t1) of the columns of `f` (kept by reference).
  TimeDerivative(const Matrix& f, double step, const Differentiation& d, Eigen::Index t0, Eigen::Index t1)
      : f_(&f), step_(step), d_(d), spectral_(d.method == DerivativeMethod::spectral) {
    if (spectral_) {
      m_ = derivative<CompiledOnUse>(f, Axis::t, 1, step, d, t0, t1);
      first_ = t0;
    }
  }

  /// Makes the times [ta, tb) of the region available to `operator()`.
  void block(Eigen::Index ta, Eigen::Index tb) {
    if (spectral_) return;
    const Eigen::Index nt = f_->cols();
    // Reach of a block's stencils: the polynomial window, or the 3 nodes of the one-sided stencil at an
    // end (the sub-block then keeps at least 3 columns, and its central rows are the grid's).
    const Eigen::Index reach = d_.method == DerivativeMethod::polynomial ? Eigen::Index(d_.half_width) : 3;
    const Eigen::Index a = std::max<Eigen::Index>(0, ta - reach), b = std::min(nt, tb + reach);
    m_ = derivative<CompiledOnUse>(f_->middleCols(a, b - a), Axis::t, 1, step_, d_, ta - a, tb - a);
    first_ = ta;
  }

  /// The derivative at row r and time t (in the current block).
  [[nodiscard]] double operator()(Eigen::Index r, Eigen::Index t) const { return m_(r, t - first_); }

 private:
  const Matrix* f_;
  double step_;
  Differentiation d_;
  bool spectral_;
  Matrix m_;
  Eigen::Index first_ = 0;
};

/// The region of a 1-D system: x nodes [xb, xb + lx), t nodes [tb, te).
struct Region1d {
  Eigen::Index xb = 0, lx = 0, tb = 0, te = 0;
};

/// The terms, targets and sample points of the 1-D system (s.terms, is_complex, targets, x_index,
/// t_index; the points sorted by t, then x), with the checks of `build_linear_system` (messages
/// naming `fn`). \return the region.
template <class CompiledOnUse = void>
Region1d prepare_system(const FieldData& u, const LibrarySpec& spec, const SystemOptions& opt, const char* fn,
                        LinearSystem& s) {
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
  for (int i = 0; i < u.components(); ++i) s.targets.push_back(u.name(i) + "_t");
  return Region1d{xb, lx, tb, te};
}

/// The rows of a 1-D system, evaluated block by block of times (`block`, then `fill` for points of
/// that block), in the scalar S of the fields (double, or std::complex<double> for complex fields).
/// Each term is one product of its monomial (formed once per block) and its derivative, written into
/// its column in one pass.
template <class S>
class SystemRows {
 public:
  using Matrix = on_use_t<Eigen::MatrixXd, S>;
  using Values = Eigen::Array<S, Eigen::Dynamic, 1>;
  static constexpr bool is_complex = !std::is_same_v<S, double>;

  /// For the system `s` (terms and points from `prepare_system`) of the region `r`.
  SystemRows(const FieldData& u, const LibrarySpec& spec, const SystemOptions& opt, const LinearSystem& s,
             const Region1d& r)
      : u_(u), spec_(spec), opt_(opt), s_(s), r_(r) {
    for (const LibraryTerm& t : s.terms) {
      auto it = std::find(monomials_.begin(), monomials_.end(), t.powers);
      if (it == monomials_.end()) it = monomials_.insert(monomials_.end(), t.powers);
      term_monomial_.push_back(std::size_t(it - monomials_.begin()));
    }
    const int c = u.components();
    for (int i = 0; i < c; ++i)
      for (int q = 0; q < parts; ++q) dt_.emplace_back(part(i, q), u.t().step, opt.time, r.tb, r.te);
    dx_.resize(std::size_t(c * parts), std::vector<Matrix>(std::size_t(spec.derivative_order + 1)));
  }

  /// Differentiates the times [ta, tb) of the region.
  void block(Eigen::Index ta, Eigen::Index tb) {
    ta_ = ta;
    for (int i = 0; i < u_.components(); ++i)
      for (int q = 0; q < parts; ++q) {
        const std::size_t k = std::size_t(i * parts + q);
        dt_[k].block(ta, tb);
        for (int order = 1; order <= spec_.derivative_order; ++order)
          dx_[k][std::size_t(order)] =
              derivative<on_use_t<void, S>>(part(i, q).middleCols(ta, tb - ta), Axis::x, order, u_.x().step,
                                            opt_.space, r_.xb, r_.xb + r_.lx);
      }
  }

  /// Writes the rows of the `count` points pts[0..count) (indices of s.x_index, in the current block):
  /// real systems theta_top (count x p) and rhs_top (count x C); complex systems the stacked rows
  /// [Re Theta, -Im Theta] into theta_top, [Im Theta, Re Theta] into theta_bottom (count x 2p), Re u_t into
  /// rhs_top and Im u_t into rhs_bottom.
  void fill(const Eigen::Index* pts, Eigen::Index count, Eigen::Ref<Matrix> theta_top,
            Eigen::Ref<Matrix> theta_bottom, Eigen::Ref<Matrix> rhs_top, Eigen::Ref<Matrix> rhs_bottom) {
    const int c = u_.components(), p = int(s_.terms.size());
    const auto xi = [&](Eigen::Index k) { return s_.x_index[std::size_t(pts[k])]; };
    const auto ti = [&](Eigen::Index k) { return s_.t_index[std::size_t(pts[k])]; };
    // Gathers get(q, x, t) of part q at the points.
    const auto gather = [&](Values& v, const auto& get) {
      v.resize(count);
      for (Eigen::Index k = 0; k < count; ++k) {
        if constexpr (is_complex)
          v(k) = S(get(0, xi(k), ti(k)), get(1, xi(k), ti(k)));
        else
          v(k) = get(0, xi(k), ti(k));
      }
    };
    // Factors: the fields, then |u|^2 of complex fields, then the known functions of x.
    factor_.resize(std::size_t(c));
    dxv_.resize(std::size_t(c), std::vector<Values>(std::size_t(spec_.derivative_order + 1)));
    dtv_.resize(std::size_t(c));
    for (int i = 0; i < c; ++i) {
      gather(factor_[std::size_t(i)],
             [&](int q, Eigen::Index x, Eigen::Index t) { return part(i, q)(x, t); });
      const std::size_t b = std::size_t(i * parts);
      gather(dtv_[std::size_t(i)], [&](int q, Eigen::Index x, Eigen::Index t) { return dt_[b + q](x, t); });
      for (int order = 1; order <= spec_.derivative_order; ++order)
        gather(dxv_[std::size_t(i)][std::size_t(order)], [&](int q, Eigen::Index x, Eigen::Index t) {
          return dx_[b + std::size_t(q)][std::size_t(order)](x - r_.xb, t - ta_);
        });
    }
    if constexpr (is_complex)
      if (spec_.abs_squared)
        for (int i = 0; i < c; ++i) factor_.push_back(factor_[std::size_t(i)].abs2().template cast<S>());
    for (const KnownFactor& kf : spec_.known) {
      Values v(count);
      for (Eigen::Index k = 0; k < count; ++k) v(k) = S(kf.values(xi(k)));
      factor_.push_back(std::move(v));
    }
    // Monomials, each once (the products in the order of the factors).
    mono_.resize(monomials_.size());
    for (std::size_t m = 0; m < monomials_.size(); ++m) {
      mono_[m].setOnes(count);
      for (std::size_t f = 0; f < monomials_[m].size(); ++f)
        for (int k = 0; k < monomials_[m][f]; ++k) mono_[m] *= factor_[f];
    }
    for (int j = 0; j < p; ++j) {
      const LibraryTerm& t = s_.terms[std::size_t(j)];
      const Values& m = mono_[term_monomial_[std::size_t(j)]];
      if constexpr (is_complex) {
        if (t.derivative_field >= 0)
          value_ = m * dxv_[std::size_t(t.derivative_field)][std::size_t(t.derivative_order)];
        else
          value_ = m;
        theta_top.col(j) = value_.real().matrix();
        theta_top.col(p + j) = -value_.imag().matrix();
        theta_bottom.col(j) = value_.imag().matrix();
        theta_bottom.col(p + j) = value_.real().matrix();
      } else {
        if (t.derivative_field >= 0)
          theta_top.col(j) =
              (m * dxv_[std::size_t(t.derivative_field)][std::size_t(t.derivative_order)]).matrix();
        else
          theta_top.col(j) = m.matrix();
      }
    }
    for (int i = 0; i < c; ++i) {
      if constexpr (is_complex) {
        rhs_top.col(i) = dtv_[std::size_t(i)].real().matrix();
        rhs_bottom.col(i) = dtv_[std::size_t(i)].imag().matrix();
      } else {
        rhs_top.col(i) = dtv_[std::size_t(i)].matrix();
      }
    }
    factor_.resize(std::size_t(c));  // drop the derived factors for the next block
  }

 private:
  static constexpr int parts = is_complex ? 2 : 1;
  const Matrix& part(int i, int q) const { return q == 0 ? u_.real(i) : u_.imag(i); }

  const FieldData& u_;
  const LibrarySpec& spec_;
  const SystemOptions& opt_;
  const LinearSystem& s_;
  Region1d r_;
  std::vector<std::vector<int>> monomials_;
  std::vector<std::size_t> term_monomial_;
  std::vector<TimeDerivative<on_use_t<void, S>>> dt_;  // per field and part
  std::vector<std::vector<Matrix>> dx_;                // per field and part, per order: lx x block
  Eigen::Index ta_ = 0;
  std::vector<Values> factor_, dtv_, mono_;
  std::vector<std::vector<Values>> dxv_;
  Values value_;
};

/// Calls rows.block(ta, tb) and then f(k0, k1) for each block of times holding points, [k0, k1) the
/// points of the block (s's points are sorted by t).
template <class S, class F>
void for_each_block(SystemRows<S>& rows, const LinearSystem& s, const Region1d& r, F&& f) {
  const Eigen::Index n = s.points();
  const Eigen::Index bt = std::max<Eigen::Index>(1, system_block_points / r.lx);
  Eigen::Index k0 = 0;
  for (Eigen::Index ta = r.tb; ta < r.te && k0 < n; ta += bt) {
    const Eigen::Index tb = std::min(r.te, ta + bt);
    Eigen::Index k1 = k0;
    while (k1 < n && s.t_index[std::size_t(k1)] < tb) ++k1;
    if (k1 == k0) continue;
    rows.block(ta, tb);
    f(k0, k1);
    k0 = k1;
  }
}

/// Calls f(rows) with the `SystemRows` that s needs: complex for a complex field, real otherwise.
template <class F>
void with_system_rows(const FieldData& u, const LibrarySpec& spec, const SystemOptions& opt,
                      const LinearSystem& s, const Region1d& r, F&& f) {
  if (s.is_complex) {
    SystemRows<std::complex<double>> rows(u, spec, opt, s, r);
    f(rows);
  } else {
    SystemRows<double> rows(u, spec, opt, s, r);
    f(rows);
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
  const detail::Region1d r = detail::prepare_system<CompiledOnUse>(u, spec, opt, fn, s);
  const Eigen::Index n = s.points(), p = s.features(), c = u.components();
  std::vector<Eigen::Index> pts(static_cast<std::size_t>(n));
  std::iota(pts.begin(), pts.end(), Eigen::Index(0));
  const auto build = [&](auto& rows) {
    detail::for_each_block(rows, s, r, [&](Eigen::Index k0, Eigen::Index k1) {
      const Eigen::Index k = k1 - k0, b = s.is_complex ? n + k0 : k0;  // imaginary rows: n + point
      rows.fill(pts.data() + k0, k, s.theta.middleRows(k0, k), s.theta.middleRows(b, k),
                s.rhs.middleRows(k0, k), s.rhs.middleRows(b, k));
    });
  };
  s.theta.resize(s.is_complex ? 2 * n : n, s.is_complex ? 2 * p : p);
  s.rhs.resize(s.theta.rows(), c);
  detail::with_system_rows(u, spec, opt, s, r, build);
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
/// other (u_xy: along x, then along y), lap(u) = u_xx + u_yy. The derivatives are computed block by
/// block of times (about 4096 grid points at once: one time at 256^2) and gathered at the block's points,
/// so that memory beyond the field scales with the points and one block, not with the grid; the values
/// equal those of `derivative_2d` and `derivative` on the whole grid (the same arithmetic). The returned
/// system is real (theta N x p, rhs N x C) with x_index, y_index and t_index set, and serves `identify`.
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
  const auto gather = [&](const Matrix& m) {
    Eigen::ArrayXd v(n);
    for (Eigen::Index k = 0; k < n; ++k)
      v(k) = m(s.x_index[std::size_t(k)] + nx * s.y_index[std::size_t(k)], s.t_index[std::size_t(k)]);
    return v;
  };
  std::vector<Eigen::ArrayXd> factor;
  for (int i = 0; i < c; ++i) factor.push_back(gather(u.field(i)));
  for (const KnownField2d& k : spec.known) factor.push_back(gather(k.values));
  // The partial derivatives the terms need, key (field, 5 order along x + order along y); lap as the sum.
  std::vector<std::vector<Eigen::ArrayXd>> dvals(static_cast<std::size_t>(c),
                                                 std::vector<Eigen::ArrayXd>(25));
  for (const LibraryTerm& t : s.terms) {
    if (t.derivative_field < 0) continue;
    std::vector<Eigen::ArrayXd>& slots = dvals[std::size_t(t.derivative_field)];
    if (t.y_order < 0) {
      slots[10].resize(n);  // (2, 0)
      slots[2].resize(n);   // (0, 2)
    } else {
      slots[std::size_t(5 * (t.derivative_order - t.y_order) + t.y_order)].resize(n);
    }
  }
  s.rhs.resize(n, c);
  std::vector<detail::TimeDerivative<CompiledOnUse>> dt;
  for (int i = 0; i < c; ++i) dt.emplace_back(u.field(i), u.t().step, opt.time, mt, nt - mt);
  const Eigen::Index bt = std::max<Eigen::Index>(1, detail::system_block_points / (nx * ny));
  Eigen::Index k0 = 0;
  for (Eigen::Index ta = mt; ta < nt - mt && k0 < n; ta += bt) {
    const Eigen::Index tb = std::min(nt - mt, ta + bt);
    Eigen::Index k1 = k0;
    while (k1 < n && s.t_index[std::size_t(k1)] < tb) ++k1;
    if (k1 == k0) continue;
    const auto node = [&](Eigen::Index k) {
      return s.x_index[std::size_t(k)] + nx * s.y_index[std::size_t(k)];
    };
    for (int i = 0; i < c; ++i) {
      const auto f = u.field(i).middleCols(ta, tb - ta);
      for (int key = 0; key < 25; ++key) {
        Eigen::ArrayXd& slot = dvals[std::size_t(i)][std::size_t(key)];
        if (slot.size() == 0) continue;
        const int ox = key / 5, oy = key % 5;
        Matrix m;
        if (ox > 0) m = derivative_2d<CompiledOnUse>(f, nx, ny, Axis2d::x, ox, u.x().step, opt.space);
        if (oy > 0)
          m = ox > 0 ? derivative_2d<CompiledOnUse>(m, nx, ny, Axis2d::y, oy, u.y().step, opt.space)
                     : derivative_2d<CompiledOnUse>(f, nx, ny, Axis2d::y, oy, u.y().step, opt.space);
        for (Eigen::Index k = k0; k < k1; ++k) slot(k) = m(node(k), s.t_index[std::size_t(k)] - ta);
      }
      dt[std::size_t(i)].block(ta, tb);
      for (Eigen::Index k = k0; k < k1; ++k)
        s.rhs(k, i) = dt[std::size_t(i)](node(k), s.t_index[std::size_t(k)]);
    }
    k0 = k1;
  }
  s.theta.resize(n, p);
  Eigen::ArrayXd value(n);
  for (int j = 0; j < p; ++j) {
    const LibraryTerm& t = s.terms[std::size_t(j)];
    value.setOnes();
    for (std::size_t f = 0; f < t.powers.size(); ++f)
      for (int k = 0; k < t.powers[f]; ++k) value *= factor[f];
    if (t.derivative_field >= 0) {
      const std::vector<Eigen::ArrayXd>& slots = dvals[std::size_t(t.derivative_field)];
      if (t.y_order < 0)
        value *= slots[10] + slots[2];
      else
        value *= slots[std::size_t(5 * (t.derivative_order - t.y_order) + t.y_order)];
    }
    s.theta.col(j) = value.matrix();
  }
  for (int i = 0; i < c; ++i) s.targets.push_back(u.name(i) + "_t");
  return s;
}

}  // namespace ctrlkit::identification::pde
