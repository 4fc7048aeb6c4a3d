// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `LibrarySpec` and `library_terms`: the candidate terms of a PDE, products of polynomial terms in the
/// fields (and |u|^2, and known functions of x) with one spatial derivative, with readable names;
/// `LibrarySpec2d` and `library_terms_2d`: the same for fields u(x, y, t), with mixed derivatives.

#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>
#include <ctrlkit/identification/pde/field.hpp>

namespace ctrlkit::identification::pde {

/// A known real function of x that may multiply the terms, e.g. a potential V(x) = x^2 / 2.
struct KnownFactor {
  std::string name;        ///< its name in the equation, e.g. "V"
  Eigen::VectorXd values;  ///< its value at each x node (nx)
};

/// Which terms the library holds: every product m d with
/// - m a monomial in the factors of total degree <= `degree`: each field u (degree 1), |u|^2 for each
///   complex field if `abs_squared` (degree 2), and each known factor (degree 1); m = 1 is degree 0;
/// - d either 1 or one spatial derivative u_x, u_xx, ... of one field, of order 1..`derivative_order`.
/// The term 1 (m = d = 1) is included only if `constant`. PDE-FIND's `build_Theta` with P = degree,
/// D = derivative_order gives the same terms for a real field (its "u^2 u_xx" is ours).
struct LibrarySpec {
  int degree = 2;                  ///< highest total degree of the monomial m (>= 0)
  int derivative_order = 3;        ///< highest spatial derivative (0..4)
  bool abs_squared = true;         ///< complex fields: |u|^2 is a factor (so |u|^2 u is a term at degree 3)
  bool constant = true;            ///< include the term 1
  std::vector<KnownFactor> known;  ///< extra degree-1 factors, functions of x
};

/// One term m d of the library.
struct LibraryTerm {
  /// powers[f] of factor f; factors are the fields, then |u_c|^2 of each complex field (if
  /// abs_squared), then the known factors.
  std::vector<int> powers;
  int derivative_field = -1;  ///< field differentiated in d, -1 if d = 1
  int derivative_order = 0;   ///< order of d (0 if d = 1)
  std::string name;           ///< e.g. "u u_x", "u^2 u_xx", "|u|^2 u", "V u", "1"
  /// Weak-form library only (`build_weak_system`): if > 0, the term is d^outer_order/dx^outer_order of
  /// the monomial `powers` (e.g. "(u^2)_xx"), with derivative_field = -1.
  int outer_order = 0;
  /// 2-D libraries only (`library_terms_2d`): the order of d along y (derivative_order - y_order along
  /// x), or -1 if d is the Laplacian lap(u) = u_xx + u_yy.
  int y_order = 0;
};

namespace detail {

/// Spatial-derivative name u_x, u_xx, ...
inline std::string derivative_name(const std::string& field, int order) {
  return field + "_" + std::string(std::size_t(order), 'x');
}

/// Exponent suffix "" or "^k".
inline std::string power_suffix(int k) { return k == 1 ? std::string() : "^" + std::to_string(k); }

/// Every exponent vector of the factors (of degrees `factor_degree`) with total degree <= `degree`, ordered
/// by total degree and within a degree graded lexicographically (u^2, u v, v^2: higher powers of earlier
/// factors first).
template <class CompiledOnUse = void>
[[nodiscard]] std::vector<std::vector<int>> monomial_exponents(const std::vector<int>& factor_degree,
                                                               int degree) {
  const int nf = int(factor_degree.size());
  std::vector<std::vector<int>> monomials;
  std::vector<int> p(std::size_t(nf), 0);
  const auto recurse = [&](auto&& self, int f, int left) -> void {  // depth first, then sorted stably
    if (f == nf) {
      monomials.push_back(p);
      return;
    }
    for (int k = left / factor_degree[std::size_t(f)]; k >= 0; --k) {
      p[std::size_t(f)] = k;
      self(self, f + 1, left - k * factor_degree[std::size_t(f)]);
    }
    p[std::size_t(f)] = 0;
  };
  recurse(recurse, 0, degree);
  const auto degree_of = [&](const std::vector<int>& q) {
    int d = 0;
    for (int f = 0; f < nf; ++f) d += q[std::size_t(f)] * factor_degree[std::size_t(f)];
    return d;
  };
  std::stable_sort(monomials.begin(), monomials.end(),
                   [&](const auto& a, const auto& b) { return degree_of(a) < degree_of(b); });
  return monomials;
}

}  // namespace detail

/// The terms of `spec` for the fields of `u`, ordered by the degree of m, then graded
/// lexicographically in the factors (u^2, u v, v^2), then by the derivative (1, u_x, u_xx, ..., u,
/// u u_x, ...).
/// \throws ctrlkit::invalid_argument on a negative degree, a derivative order outside 0..4, a known
/// factor without a name or not of nx values or not finite, or a library of no term.
template <class CompiledOnUse = void>
[[nodiscard]] std::vector<LibraryTerm> library_terms(const FieldData& u, const LibrarySpec& spec) {
  constexpr const char* fn = "ctrlkit::identification::pde::library_terms";
  CTRLKIT_REQUIRE(spec.degree >= 0, fn, "degree must be >= 0, got ", spec.degree);
  CTRLKIT_REQUIRE(spec.derivative_order >= 0 && spec.derivative_order <= 4, fn,
                  "derivative_order must be in 0..4, got ", spec.derivative_order);
  for (const KnownFactor& k : spec.known) {
    CTRLKIT_REQUIRE(!k.name.empty(), fn, "a known factor has no name");
    CTRLKIT_REQUIRE(k.values.size() == u.x().size, fn, "known factor ", k.name, ": expected ", u.x().size,
                    " values (one per x node), got ", k.values.size());
    CTRLKIT_REQUIRE_FINITE(k.values, fn, "known factor ", k.name);
  }
  const int c = u.components();
  const int na = u.is_complex() && spec.abs_squared ? c : 0;
  const int nf = c + na + int(spec.known.size());
  std::vector<int> fdeg(std::size_t(nf), 1);
  std::vector<std::string> fname(static_cast<std::size_t>(nf));
  for (int i = 0; i < c; ++i) fname[std::size_t(i)] = u.name(i);
  for (int i = 0; i < na; ++i) {
    fdeg[std::size_t(c + i)] = 2;
    fname[std::size_t(c + i)] = "|" + u.name(i) + "|";
  }
  for (std::size_t i = 0; i < spec.known.size(); ++i) fname[std::size_t(c + na) + i] = spec.known[i].name;

  const std::vector<std::vector<int>> monomials =
      detail::monomial_exponents<CompiledOnUse>(fdeg, spec.degree);

  std::vector<LibraryTerm> terms;
  for (const std::vector<int>& m : monomials) {
    // Name order: known factors, |u|^2, fields (so "V u", "|u|^2 u", "u u_x").
    std::string mname;
    const auto append = [&](const std::string& s) {
      if (!mname.empty()) mname += ' ';
      mname += s;
    };
    for (int f = c + na; f < nf; ++f)
      if (m[std::size_t(f)] > 0) append(fname[std::size_t(f)] + detail::power_suffix(m[std::size_t(f)]));
    for (int f = c; f < c + na; ++f)
      if (m[std::size_t(f)] > 0) append(fname[std::size_t(f)] + "^" + std::to_string(2 * m[std::size_t(f)]));
    for (int f = 0; f < c; ++f)
      if (m[std::size_t(f)] > 0) append(fname[std::size_t(f)] + detail::power_suffix(m[std::size_t(f)]));
    for (int field = -1; field < c; ++field)
      for (int order = field < 0 ? 0 : 1; order <= (field < 0 ? 0 : spec.derivative_order); ++order) {
        if (field < 0 && mname.empty() && !spec.constant) continue;
        LibraryTerm t{m, field, order, mname};
        if (field >= 0) {
          if (!mname.empty()) t.name += ' ';
          t.name += detail::derivative_name(u.name(field), order);
        }
        if (t.name.empty()) t.name.push_back('1');  // not = "1": GCC 12 -O3 reports a false -Wrestrict
        terms.push_back(std::move(t));
      }
  }
  CTRLKIT_REQUIRE(!terms.empty(), fn, "the library has no term");
  return terms;
}

/// A known degree-1 factor of a 2-D library that is not regressed, e.g. the velocity (u, v) in the
/// vorticity equation: its values at every node and time, (nx ny) x nt like `FieldData2d::field`.
struct KnownField2d {
  std::string name;        ///< its name in the equation, e.g. "u"
  Eigen::MatrixXd values;  ///< (nx ny) x nt
};

/// Which terms a 2-D library holds: every product m d with m a monomial of total degree <= `degree` in
/// the known fields and the fields (each degree 1; m = 1 is degree 0) and d either 1 or one spatial
/// derivative of one field of total order 1..`derivative_order`: u_x, u_y; u_xx, u_xy, u_yy (or the
/// single term lap(u) = u_xx + u_yy if `laplacian`); u_xxx, u_xxy, ... Names: "u v_xy", "u^2 lap(v)".
struct LibrarySpec2d {
  int degree = 3;                   ///< highest total degree of m (>= 0)
  int derivative_order = 2;         ///< highest total order of d (0..4)
  bool laplacian = false;           ///< order 2: lap(u) in place of u_xx, u_xy, u_yy
  bool constant = true;             ///< include the term 1
  std::vector<KnownField2d> known;  ///< extra degree-1 factors (named before the fields)
};

/// The terms of `spec` for the fields of `u`: `LibraryTerm`s whose powers index the fields, then the
/// known fields, with derivative_order the total order of d and y_order its order along y (-1: lap).
/// Ordered by the degree of m, graded lexicographically (u^2, u v, v^2), then by d (1, u_x, u_y, u_xx,
/// u_xy, u_yy, ..., v_x, ...). \throws ctrlkit::invalid_argument on a negative degree, a derivative
/// order outside 0..4, a known field without a name, of another shape than the fields or not finite,
/// or a library of no term.
template <class CompiledOnUse = void>
[[nodiscard]] std::vector<LibraryTerm> library_terms_2d(const FieldData2d& u, const LibrarySpec2d& spec) {
  constexpr const char* fn = "ctrlkit::identification::pde::library_terms_2d";
  CTRLKIT_REQUIRE(spec.degree >= 0, fn, "degree must be >= 0, got ", spec.degree);
  CTRLKIT_REQUIRE(spec.derivative_order >= 0 && spec.derivative_order <= 4, fn,
                  "derivative_order must be in 0..4, got ", spec.derivative_order);
  for (const KnownField2d& k : spec.known) {
    CTRLKIT_REQUIRE(!k.name.empty(), fn, "a known field has no name");
    CTRLKIT_REQUIRE(k.values.rows() == u.x().size * u.y().size && k.values.cols() == u.t().size, fn,
                    "known field ", k.name, ": expected ", u.x().size * u.y().size, "x", u.t().size,
                    " ((x points y points) x t points), got ", k.values.rows(), "x", k.values.cols());
    CTRLKIT_REQUIRE_FINITE(k.values, fn, "known field ", k.name);
  }
  const int c = u.components(), nf = c + int(spec.known.size());
  std::vector<std::string> fname(static_cast<std::size_t>(nf));
  for (int i = 0; i < c; ++i) fname[std::size_t(i)] = u.name(i);
  for (std::size_t i = 0; i < spec.known.size(); ++i) fname[std::size_t(c) + i] = spec.known[i].name;
  const std::vector<std::vector<int>> monomials =
      detail::monomial_exponents<CompiledOnUse>(std::vector<int>(std::size_t(nf), 1), spec.degree);
  std::vector<LibraryTerm> terms;
  for (const std::vector<int>& m : monomials) {
    std::string mname;
    const auto append = [&](const std::string& s) {
      if (!mname.empty()) mname += ' ';
      mname += s;
    };
    for (int f = c; f < nf; ++f)
      if (m[std::size_t(f)] > 0) append(fname[std::size_t(f)] + detail::power_suffix(m[std::size_t(f)]));
    for (int f = 0; f < c; ++f)
      if (m[std::size_t(f)] > 0) append(fname[std::size_t(f)] + detail::power_suffix(m[std::size_t(f)]));
    if (!mname.empty() || spec.constant) {
      LibraryTerm t{m, -1, 0, mname};
      if (t.name.empty()) t.name.push_back('1');
      terms.push_back(std::move(t));
    }
    for (int field = 0; field < c; ++field)
      for (int order = 1; order <= spec.derivative_order; ++order)
        for (int oy = 0; oy <= order; ++oy) {
          const bool lap = spec.laplacian && order == 2;
          if (lap && oy > 0) break;
          LibraryTerm t{m, field, order, mname};
          t.y_order = lap ? -1 : oy;
          if (!t.name.empty()) t.name += ' ';
          t.name += lap ? "lap(" + u.name(field) + ")"
                        : u.name(field) + "_" + std::string(std::size_t(order - oy), 'x') +
                              std::string(std::size_t(oy), 'y');
          terms.push_back(std::move(t));
        }
  }
  CTRLKIT_REQUIRE(!terms.empty(), fn, "the library has no term");
  return terms;
}

}  // namespace ctrlkit::identification::pde
