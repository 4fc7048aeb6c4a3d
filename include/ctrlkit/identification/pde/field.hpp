// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// `FieldData`: samples u(x, t) of one or several (real or complex) fields on a uniform 1-D grid;
/// `FieldData2d`: real fields u(x, y, t) on a uniform 2-D grid.

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/on_use.hpp>

namespace ctrlkit::identification::pde {

/// A uniform grid start + i step, i = 0..size-1.
struct UniformGrid {
  double start = 0.0;     ///< first node
  double step = 1.0;      ///< spacing (> 0)
  Eigen::Index size = 0;  ///< number of nodes
  /// The i-th node.
  [[nodiscard]] double operator[](Eigen::Index i) const noexcept { return start + double(i) * step; }
};

/// Checks that `s` is a uniform grid and returns it: at least 2 finite nodes, strictly increasing,
/// every node within `rtol` * step of start + i step, with step = (s_last - s_0) / (size - 1).
/// \throws ctrlkit::invalid_argument naming `func` and `what` (e.g. "x") otherwise.
template <class CompiledOnUse = void>
[[nodiscard]] UniformGrid make_uniform_grid(
    const Eigen::Ref<const on_use_t<Eigen::VectorXd, CompiledOnUse>>& s, const char* func, const char* what,
    double rtol = 1e-6) {
  const Eigen::Index n = s.size();
  CTRLKIT_REQUIRE(n >= 2, func, what, ": a grid needs at least 2 nodes, got ", n);
  CTRLKIT_REQUIRE_FINITE(s, func, what, " nodes");
  const double h = (s(n - 1) - s(0)) / double(n - 1);
  CTRLKIT_REQUIRE(h > 0.0, func, what, ": the grid must be increasing, got first ", s(0), " and last ",
                  s(n - 1));
  for (Eigen::Index i = 0; i < n; ++i)
    CTRLKIT_REQUIRE(std::abs(s(i) - (s(0) + double(i) * h)) <= rtol * h, func, what,
                    ": the grid is not uniform: node ", i, " is ", s(i), ", expected ", s(0) + double(i) * h,
                    " (step ", h, ", tolerance ", rtol, " steps)");
  return UniformGrid{s(0), h, n};
}

/// Samples of C fields u_c(x_i, t_j) on a uniform grid in x (rows) and t (columns). A real field is one
/// nx x nt matrix; a complex field is stored as its real and imaginary parts, each nx x nt.
///
/// Complex fields are kept as stacked real and imaginary parts rather than in complex arithmetic:
/// differentiation is real-linear, so each part is differentiated on its own (real FFTs, real
/// stencils, exactly); the regression u_t = Theta c with complex Theta and c is solved exactly as
/// the real system [Re Theta, -Im Theta; Im Theta, Re Theta] [Re c; Im c] = [Re u_t; Im u_t], which
/// reuses SINDy's real Gram accumulation and optimizers unchanged (see `build_linear_system`).
class FieldData {
 public:
  /// Real fields: `components[c]` is nx x nt, row i at x(i), column j at t(j). `names` (default u, v,
  /// w, ...) name the components in the identified equations.
  /// \throws ctrlkit::invalid_argument on a non-uniform x or t, a component whose shape is not
  /// x.size() x t.size() (ragged data), a non-finite value, or a names list of the wrong length.
  FieldData(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& t,
            std::vector<Eigen::MatrixXd> components, std::vector<std::string> names = {},
            double grid_rtol = 1e-6)
      : FieldData(x, t, std::move(components), {}, std::move(names), grid_rtol, false) {}

  /// Complex fields u_c = re[c] + i im[c] (each nx x nt). \throws as the real constructor, and if
  /// re and im differ in count or shape.
  [[nodiscard]] static FieldData complex(const Eigen::Ref<const Eigen::VectorXd>& x,
                                         const Eigen::Ref<const Eigen::VectorXd>& t,
                                         std::vector<Eigen::MatrixXd> re, std::vector<Eigen::MatrixXd> im,
                                         std::vector<std::string> names = {}, double grid_rtol = 1e-6) {
    return FieldData(x, t, std::move(re), std::move(im), std::move(names), grid_rtol, true);
  }

  /// True if the fields are complex.
  [[nodiscard]] bool is_complex() const noexcept { return complex_; }
  /// Number of fields C.
  [[nodiscard]] int components() const noexcept { return int(re_.size()); }
  /// Real part (the field itself if real) of field c, nx x nt.
  [[nodiscard]] const Eigen::MatrixXd& real(int c) const { return re_.at(std::size_t(c)); }
  /// Imaginary part of field c (complex fields only).
  [[nodiscard]] const Eigen::MatrixXd& imag(int c) const {
    CTRLKIT_REQUIRE(complex_, "ctrlkit::identification::pde::FieldData::imag", "the fields are real");
    return im_.at(std::size_t(c));
  }
  /// Name of field c.
  [[nodiscard]] const std::string& name(int c) const { return names_.at(std::size_t(c)); }
  /// The x grid (rows).
  [[nodiscard]] const UniformGrid& x() const noexcept { return x_; }
  /// The t grid (columns).
  [[nodiscard]] const UniformGrid& t() const noexcept { return t_; }

 private:
  FieldData(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& t,
            std::vector<Eigen::MatrixXd> re, std::vector<Eigen::MatrixXd> im, std::vector<std::string> names,
            double grid_rtol, bool is_complex)
      : x_(make_uniform_grid(x, "ctrlkit::identification::pde::FieldData", "x", grid_rtol)),
        t_(make_uniform_grid(t, "ctrlkit::identification::pde::FieldData", "t", grid_rtol)),
        re_(std::move(re)),
        im_(std::move(im)),
        names_(std::move(names)),
        complex_(is_complex) {
    constexpr const char* fn = "ctrlkit::identification::pde::FieldData";
    CTRLKIT_REQUIRE(!re_.empty(), fn, "need at least one field");
    if (complex_)
      CTRLKIT_REQUIRE(im_.size() == re_.size(), fn, "expected ", re_.size(), " imaginary parts, got ",
                      im_.size());
    if (names_.empty()) {
      static constexpr const char* defaults[] = {"u", "v", "w"};
      for (std::size_t c = 0; c < re_.size(); ++c)
        names_.push_back(c < 3 ? defaults[c] : "u" + std::to_string(c));
    }
    CTRLKIT_REQUIRE(names_.size() == re_.size(), fn, "expected ", re_.size(), " names, got ", names_.size());
    for (std::size_t c = 0; c < re_.size(); ++c)
      for (int part = 0; part < (complex_ ? 2 : 1); ++part) {
        const Eigen::MatrixXd& f = part == 0 ? re_[c] : im_[c];
        const char* which = complex_ ? (part == 0 ? " (real part)" : " (imaginary part)") : "";
        CTRLKIT_REQUIRE(f.rows() == x_.size && f.cols() == t_.size, fn, "field ", names_[c], which,
                        ": expected ", x_.size, "x", t_.size, " (x points x t points), got ", f.rows(), "x",
                        f.cols());
        CTRLKIT_REQUIRE_FINITE(f, fn, "field ", names_[c], which, " (x index, t index)");
      }
  }

  UniformGrid x_, t_;
  std::vector<Eigen::MatrixXd> re_, im_;
  std::vector<std::string> names_;
  bool complex_ = false;
};

/// Samples of C real fields u_c(x_i, y_j, t_k) on a uniform grid in x, y and t. Component c is an
/// (nx ny) x nt matrix: row i + nx j holds the node (x_i, y_j) (x fastest), column k the time t_k; the
/// layout `Simulation2d` (solvers_2d.hpp) returns.
class FieldData2d {
 public:
  /// `components[c]` is (nx ny) x nt; `names` default to u, v, w, ...
  /// \throws ctrlkit::invalid_argument on a non-uniform x, y or t, a component of another shape, a
  /// non-finite value, or a names list of the wrong length.
  FieldData2d(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& y,
              const Eigen::Ref<const Eigen::VectorXd>& t, std::vector<Eigen::MatrixXd> components,
              std::vector<std::string> names = {}, double grid_rtol = 1e-6)
      : x_(make_uniform_grid(x, "ctrlkit::identification::pde::FieldData2d", "x", grid_rtol)),
        y_(make_uniform_grid(y, "ctrlkit::identification::pde::FieldData2d", "y", grid_rtol)),
        t_(make_uniform_grid(t, "ctrlkit::identification::pde::FieldData2d", "t", grid_rtol)),
        u_(std::move(components)),
        names_(std::move(names)) {
    constexpr const char* fn = "ctrlkit::identification::pde::FieldData2d";
    CTRLKIT_REQUIRE(!u_.empty(), fn, "need at least one field");
    if (names_.empty()) {
      static constexpr const char* defaults[] = {"u", "v", "w"};
      for (std::size_t c = 0; c < u_.size(); ++c)
        names_.push_back(c < 3 ? defaults[c] : "u" + std::to_string(c));
    }
    CTRLKIT_REQUIRE(names_.size() == u_.size(), fn, "expected ", u_.size(), " names, got ", names_.size());
    for (std::size_t c = 0; c < u_.size(); ++c) {
      CTRLKIT_REQUIRE(u_[c].rows() == x_.size * y_.size && u_[c].cols() == t_.size, fn, "field ", names_[c],
                      ": expected ", x_.size * y_.size, "x", t_.size,
                      " ((x points y points) x t points), got ", u_[c].rows(), "x", u_[c].cols());
      CTRLKIT_REQUIRE_FINITE(u_[c], fn, "field ", names_[c], " (node index i + nx j, t index)");
    }
  }

  /// Number of fields C.
  [[nodiscard]] int components() const noexcept { return int(u_.size()); }
  /// Field c, (nx ny) x nt.
  [[nodiscard]] const Eigen::MatrixXd& field(int c) const { return u_.at(std::size_t(c)); }
  /// Name of field c.
  [[nodiscard]] const std::string& name(int c) const { return names_.at(std::size_t(c)); }
  /// The x grid.
  [[nodiscard]] const UniformGrid& x() const noexcept { return x_; }
  /// The y grid.
  [[nodiscard]] const UniformGrid& y() const noexcept { return y_; }
  /// The t grid.
  [[nodiscard]] const UniformGrid& t() const noexcept { return t_; }

 private:
  UniformGrid x_, y_, t_;
  std::vector<Eigen::MatrixXd> u_;
  std::vector<std::string> names_;
};

}  // namespace ctrlkit::identification::pde
