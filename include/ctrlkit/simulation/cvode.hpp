// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// \file
/// A generic ODE integrator `dx/dt = F(t, x)` on SUNDIALS CVODE, with Newton Jacobians by forward-mode
/// automatic differentiation. This module is the only code in ctrlkit that includes SUNDIALS.

#include <algorithm>
#include <concepts>
#include <exception>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <Eigen/Core>

#include <ctrlkit/autodiff/dual.hpp>
#include <ctrlkit/core/assert.hpp>
#include <ctrlkit/core/status.hpp>
#include <ctrlkit/core/types.hpp>
#include <ctrlkit/simulation/detail/sundials_handles.hpp>
#include <ctrlkit/simulation/options.hpp>
#include <ctrlkit/simulation/trajectory.hpp>

namespace ctrlkit::simulation {

/// A right-hand side `F(t, x)` that can be evaluated with `double` states of dimension `N`.
template <class F, int N>
concept OdeRhs = requires(const F& f, double t, const Vector<double, N>& x) {
  { f(t, x) } -> std::convertible_to<Vector<double, N>>;
};

namespace detail {
/// `F::jacobian_directions` if `F` declares it (a positive constant), else 0 (no preference).
template <class F>
[[nodiscard]] consteval int declared_jacobian_directions() {
  if constexpr (requires { std::remove_cvref_t<F>::jacobian_directions; })
    return std::remove_cvref_t<F>::jacobian_directions;
  else
    return 0;
}
}  // namespace detail

/// The AD scalar the integrator uses for the Jacobian of an `N`-state right-hand side `F`:
/// `ad::Dual<double, N>` (all columns in one evaluation) for a static `N`, `ad::Dual<double, 1>` (one
/// column per evaluation) for a dynamic size. A right-hand side that nests AD itself (a closed loop
/// whose controller differentiates the model, see `control::FeedbackLinearization`) may declare
/// `static constexpr int jacobian_directions = C;`: the Jacobian then takes ceil(N / C) evaluations in
/// `ad::Dual<double, C>`, and every nested AD type inside it is C + 1 instead of N + 1 doubles wide
/// (far less code to compile, for a few more evaluations per Jacobian).
template <int N, class F = void>
using JacobianDual = ad::Dual<double, (N == dynamic ? 1
                                       : (detail::declared_jacobian_directions<F>() > 0 &&
                                          detail::declared_jacobian_directions<F>() < N)
                                           ? detail::declared_jacobian_directions<F>()
                                           : N)>;

/// A right-hand side that also accepts `Vector<S, N>` and returns a vector of scalar `S` (for
/// example a generic lambda or a member template on the scalar); `S` is `JacobianDual<N, F>` when
/// checking whether AD Jacobians are available. A callable that only takes `double` states does
/// not satisfy it (its result has scalar `double`).
template <class F, int N, class S>
concept OdeRhsFor = requires(const F& f, double t, const Vector<S, N>& x) {
  {f(t, x)};
  requires std::same_as<typename std::remove_cvref_t<decltype(f(t, x))>::Scalar, S>;
};

/// True when the Jacobian of `F` can be taken by forward-mode AD.
template <class F, int N>
inline constexpr bool ad_differentiable = OdeRhsFor<F, N, JacobianDual<N, F>>;

/// The Jacobian `dF/dx (t, x)` by forward-mode AD: `JacobianDual<N, F>::directions` columns per
/// evaluation of `F` in `JacobianDual<N, F>` (one evaluation for a static N unless `F` asks for fewer
/// directions, n evaluations in `ad::Dual<double, 1>` for a dynamic size).
/// \param rhs right-hand side satisfying `OdeRhsFor<F, N, JacobianDual<N, F>>`.
/// \param t time.
/// \param x state (n entries).
/// \return the n x n Jacobian.
template <int N, class F>
requires OdeRhsFor<F, N, JacobianDual<N, F>>
[[nodiscard]] Matrix<double, N, N> rhs_jacobian(const F& rhs, double t, const Vector<double, N>& x) {
  using D = JacobianDual<N, F>;
  constexpr int C = D::directions;
  const Eigen::Index n = x.size();
  Matrix<double, N, N> J(n, n);
  Vector<D, N> xd(n);
  for (Eigen::Index i = 0; i < n; ++i) xd(i) = D(x(i));
  for (Eigen::Index j0 = 0; j0 < n; j0 += C) {
    const int c = static_cast<int>(std::min<Eigen::Index>(C, n - j0));
    for (int k = 0; k < c; ++k) xd(j0 + k).derivative(k) = 1.0;
    const Vector<D, N> fd = rhs(t, xd);
    if constexpr (N == dynamic)
      CTRLKIT_REQUIRE(fd.size() == n, "ctrlkit::simulation::rhs_jacobian", "F(t, x): expected ", n,
                      " entries, got ", fd.size());
    for (Eigen::Index i = 0; i < n; ++i)
      for (int k = 0; k < c; ++k) J(i, j0 + k) = fd(i).derivative(k);
    for (int k = 0; k < c; ++k) xd(j0 + k).derivative(k) = 0.0;
  }
  return J;
}

/// An owned CVODE integrator for `dx/dt = F(t, x)`: the SUNDIALS context, state vector, dense matrix,
/// linear and nonlinear solvers and CVODE memory are RAII members, released on every exit path.
/// Most users call `integrate` / `integrate_steps`; this class is for loops that restart CVODE
/// (sampled-data control) or drive it step by step.
///
/// An exception thrown by `F` inside CVODE's callback is caught, CVODE is told the callback failed
/// (it returns), and the exception is rethrown from `advance`. A non-finite `F` value is reported
/// to CVODE as a recoverable failure (it retries with a smaller step).
/// \tparam N state dimension (may be `dynamic`).
/// \tparam F right-hand side satisfying `OdeRhs<F, N>`; held by value.
template <int N, class F>
requires OdeRhs<F, N>
class CvodeIntegrator {
 public:
  /// True when the Newton Jacobian can come from AD.
  static constexpr bool ad_capable = ad_differentiable<F, N>;

  /// Sets CVODE up at `(t0, x0)`.
  /// \throws ctrlkit::invalid_argument for a non-finite `x0`/`t0` or bad options.
  /// \throws ctrlkit::numerical_error when SUNDIALS cannot allocate its objects.
  CvodeIntegrator(F f, double t0, const Vector<double, N>& x0, const Options& options = {})
      : f_(std::move(f)), n_(x0.size()), options_(options), x_(x0), work_(x0) {
    constexpr const char* func = "ctrlkit::simulation::CvodeIntegrator";
    CTRLKIT_REQUIRE(n_ > 0, func, "x0: expected at least one state, got 0");
    CTRLKIT_REQUIRE(std::isfinite(t0), func, "t0 must be finite, got ", t0);
    CTRLKIT_REQUIRE_FINITE(x0, func, "x0");
    detail::validate(options, n_, func);
    const auto n = static_cast<sunindextype>(n_);
    ctx_ = detail::make_sun_context();
    y_ = detail::checked(detail::NVectorHandle(N_VNew_Serial(n, ctx_.get())), "N_VNew_Serial");
    // Fused vector operations (CVODE clones every work vector from y_): the Nordsieck updates and the
    // interpolation become one loop each instead of q + 1 calls, a large share of a step for small n.
    detail::check_flag(N_VEnableFusedOps_Serial(y_.get(), SUNTRUE), "N_VEnableFusedOps_Serial");
    load(x0);
    mem_ = detail::checked(
        detail::CvodeMemoryHandle(CVodeCreate(options.method == Method::bdf ? CV_BDF : CV_ADAMS, ctx_.get())),
        "CVodeCreate");
    void* mem = mem_.get();
    detail::check_flag(CVodeSetErrHandlerFn(mem, &CvodeIntegrator::on_error, this), "CVodeSetErrHandlerFn");
    detail::check_flag(CVodeInit(mem, &CvodeIntegrator::rhs, t0, y_.get()), "CVodeInit");
    detail::check_flag(CVodeSetUserData(mem, this), "CVodeSetUserData");
    if (options.atol_vector.size() != 0) {
      detail::NVectorHandle atol(
          detail::checked(detail::NVectorHandle(N_VNew_Serial(n, ctx_.get())), "N_VNew_Serial"));
      Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(atol.get()), n_) = options.atol_vector;
      detail::check_flag(CVodeSVtolerances(mem, options.rtol, atol.get()),
                         "CVodeSVtolerances");  // CVODE copies it
    } else {
      detail::check_flag(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
    }
    detail::check_flag(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
    if (options.initial_step > 0.0)
      detail::check_flag(CVodeSetInitStep(mem, options.initial_step), "CVodeSetInitStep");
    if (options.max_step > 0.0) detail::check_flag(CVodeSetMaxStep(mem, options.max_step), "CVodeSetMaxStep");
    if (options.max_order > 0) detail::check_flag(CVodeSetMaxOrd(mem, options.max_order), "CVodeSetMaxOrd");
    if (options.iteration == Iteration::newton) {
      A_ = detail::checked(detail::SunMatrixHandle(SUNDenseMatrix(n, n, ctx_.get())), "SUNDenseMatrix");
      ls_ = detail::checked(detail::SunLinearSolverHandle(SUNLinSol_Dense(y_.get(), A_.get(), ctx_.get())),
                            "SUNLinSol_Dense");
      detail::check_flag(CVodeSetLinearSolver(mem, ls_.get(), A_.get()), "CVodeSetLinearSolver");
      if constexpr (ad_capable) {
        if (options.jacobian == Jacobian::automatic) {
          detail::check_flag(CVodeSetJacFn(mem, &CvodeIntegrator::jac), "CVodeSetJacFn");
          jacobian_by_ad_ = true;
        }
      }
    } else {
      nls_ =
          detail::checked(detail::SunNonlinearSolverHandle(SUNNonlinSol_FixedPoint(y_.get(), 0, ctx_.get())),
                          "SUNNonlinSol_FixedPoint");
      detail::check_flag(CVodeSetNonlinearSolver(mem, nls_.get()), "CVodeSetNonlinearSolver");
    }
    t_ = t0;
  }

  /// Not copyable (nor movable): CVODE holds a pointer to this object.
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  /// Not copy-assignable.
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Advances towards `tout`: to `tout` itself (`one_step = false`, CVODE interpolates) or by one
  /// internal step (`one_step = true`). Never steps past `tstop`.
  /// \return CVODE's flag (>= 0 on success; < 0 on failure, `time()` is then the time reached).
  /// \throws whatever `F` threw during the call.
  int advance(double tout, double tstop, bool one_step = false) {
    CTRLKIT_REQUIRE(tout > t_ && tstop >= tout, "ctrlkit::simulation::CvodeIntegrator::advance",
                    "need time() < tout <= tstop, got time() = ", t_, ", tout = ", tout, ", tstop = ", tstop);
    detail::check_flag(CVodeSetStopTime(mem_.get(), tstop), "CVodeSetStopTime");
    error_ = nullptr;
    realtype t = t_;
    const int flag = CVode(mem_.get(), tout, y_.get(), &t, one_step ? CV_ONE_STEP : CV_NORMAL);
    if (error_) {
      std::exception_ptr e = std::exchange(error_, nullptr);
      std::rethrow_exception(e);
    }
    if (flag < 0) {
      realtype tcur = t_;
      if (CVodeGetCurrentTime(mem_.get(), &tcur) == CV_SUCCESS) t = tcur;
      // CVODE leaves y at its last output on failure; the current internal state is the best
      // account of where the integration stopped.
      CVodeGetDky(mem_.get(), t, 0, y_.get());
    }
    t_ = t;
    x_ = Eigen::Map<const Vector<double, N>>(N_VGetArrayPointer(y_.get()), n_);
    return flag;
  }

  /// The state at `t` inside the last internal step, `[time() - h_last, time()]`, from CVODE's
  /// interpolating polynomial (`CVodeGetDky`); `time()` and `state()` are unchanged. With
  /// `advance(tf, tf, true)` this gives dense output without one `CVode` call per output time.
  /// \throws ctrlkit::invalid_argument if `t` is outside the last step (or no step was taken).
  [[nodiscard]] Vector<double, N> interpolate(double t) {
    if (!dky_) dky_ = detail::checked(detail::NVectorHandle(N_VClone(y_.get())), "N_VClone");
    const int flag = CVodeGetDky(mem_.get(), t, 0, dky_.get());
    CTRLKIT_REQUIRE(flag == CV_SUCCESS, "ctrlkit::simulation::CvodeIntegrator::interpolate", "t = ", t,
                    " is outside the last internal step (ending at time() = ", t_, ")");
    return Eigen::Map<const Vector<double, N>>(N_VGetArrayPointer(dky_.get()), n_);
  }

  /// Restarts the integration at `(t0, x0)` (keeps options and solvers; adds the statistics so far
  /// to the running totals).
  void reinit(double t0, const Vector<double, N>& x0) {
    CTRLKIT_REQUIRE_SIZE(x0, n_, 1, "ctrlkit::simulation::CvodeIntegrator::reinit", "x0");
    CTRLKIT_REQUIRE_FINITE(x0, "ctrlkit::simulation::CvodeIntegrator::reinit", "x0");
    accumulate();
    load(x0);
    detail::check_flag(CVodeReInit(mem_.get(), t0, y_.get()), "CVodeReInit");
    t_ = t0;
    x_ = x0;
    ++totals_.restarts;
  }

  /// Current time.
  [[nodiscard]] double time() const noexcept { return t_; }
  /// Current state (at `time()`).
  [[nodiscard]] const Vector<double, N>& state() const noexcept { return x_; }
  /// Number of states.
  [[nodiscard]] Eigen::Index size() const noexcept { return n_; }
  /// True when the Newton Jacobian is computed by AD.
  [[nodiscard]] bool jacobian_by_ad() const noexcept { return jacobian_by_ad_; }
  /// The right-hand side.
  [[nodiscard]] const F& rhs_function() const noexcept { return f_; }
  /// The options the integrator was set up with.
  [[nodiscard]] const Options& options() const noexcept { return options_; }
  /// The last error CVODE reported through its error handler ("" if none).
  [[nodiscard]] const std::string& cvode_message() const noexcept { return cvode_message_; }

  /// Statistics since construction (summed over restarts).
  [[nodiscard]] Statistics statistics() const {
    Statistics s = totals_;
    const Statistics c = current();
    s.steps += c.steps;
    s.rhs_evals += c.rhs_evals;
    s.rhs_evals_jacobian += c.rhs_evals_jacobian;
    s.jacobian_evals += c.jacobian_evals;
    s.linear_setups += c.linear_setups;
    s.error_test_failures += c.error_test_failures;
    s.nonlinear_iterations += c.nonlinear_iterations;
    s.nonlinear_convergence_failures += c.nonlinear_convergence_failures;
    s.last_step = c.steps > 0 ? c.last_step : totals_.last_step;
    return s;
  }

 private:
  void load(const Vector<double, N>& x) {
    Eigen::Map<Vector<double, N>>(N_VGetArrayPointer(y_.get()), n_) = x;
  }

  [[nodiscard]] Statistics current() const {
    Statistics s;
    void* mem = mem_.get();
    CVodeGetNumSteps(mem, &s.steps);
    CVodeGetNumRhsEvals(mem, &s.rhs_evals);
    CVodeGetNumErrTestFails(mem, &s.error_test_failures);
    CVodeGetNumNonlinSolvIters(mem, &s.nonlinear_iterations);
    CVodeGetNumNonlinSolvConvFails(mem, &s.nonlinear_convergence_failures);
    realtype h = 0.0;
    CVodeGetLastStep(mem, &h);
    s.last_step = h;
    if (options_.iteration == Iteration::newton) {
      CVodeGetNumJacEvals(mem, &s.jacobian_evals);
      CVodeGetNumLinRhsEvals(mem, &s.rhs_evals_jacobian);
      CVodeGetNumLinSolvSetups(mem, &s.linear_setups);
    }
    return s;
  }

  void accumulate() { totals_ = statistics(); }

  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* user) noexcept {
    auto* self = static_cast<CvodeIntegrator*>(user);
    try {
      self->work_ = Eigen::Map<const Vector<double, N>>(N_VGetArrayPointer(y), self->n_);
      const Vector<double, N> dx = self->f_(t, self->work_);
      CTRLKIT_REQUIRE(dx.size() == self->n_, "ctrlkit::simulation::CvodeIntegrator", "F(t, x): expected ",
                      self->n_, " entries, got ", dx.size());
      Eigen::Map<Vector<double, N>>(N_VGetArrayPointer(ydot), self->n_) = dx;
      return dx.allFinite() ? 0 : 1;
    } catch (...) {
      self->error_ = std::current_exception();
      return -1;
    }
  }

  static int jac(realtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix J, void* user, N_Vector /*tmp1*/,
                 N_Vector /*tmp2*/, N_Vector /*tmp3*/) noexcept {
    auto* self = static_cast<CvodeIntegrator*>(user);
    if constexpr (ad_capable) {
      try {
        self->work_ = Eigen::Map<const Vector<double, N>>(N_VGetArrayPointer(y), self->n_);
        const Matrix<double, N, N> Jx = rhs_jacobian<N>(self->f_, t, self->work_);
        Eigen::Map<Matrix<double, N, N>>(SUNDenseMatrix_Data(J), self->n_, self->n_) = Jx;
        return Jx.allFinite() ? 0 : 1;
      } catch (...) {
        self->error_ = std::current_exception();
        return -1;
      }
    } else {
      (void)t, (void)y, (void)J, (void)self;
      return -1;
    }
  }

  static void on_error(int code, const char* /*module*/, const char* function, char* msg,
                       void* user) noexcept {
    if (code >= 0) return;  // warnings (e.g. t + h == t) are not failures
    auto* self = static_cast<CvodeIntegrator*>(user);
    try {
      self->cvode_message_ = ::ctrlkit::detail::concat(function, ": ", msg);
    } catch (...) {  // out of memory while recording a message: keep the flag only
    }
  }

  F f_;
  Eigen::Index n_;
  Options options_;
  Vector<double, N> x_;
  Vector<double, N> work_;
  double t_ = 0.0;
  bool jacobian_by_ad_ = false;
  std::exception_ptr error_;
  std::string cvode_message_;
  Statistics totals_;
  // Declaration order = reverse destruction order: CVODE memory goes first, the context last.
  detail::SunContextHandle ctx_;
  detail::NVectorHandle y_;
  detail::NVectorHandle dky_;  // interpolate()'s output, made on first use
  detail::SunMatrixHandle A_;
  detail::SunLinearSolverHandle ls_;
  detail::SunNonlinearSolverHandle nls_;
  detail::CvodeMemoryHandle mem_;
};

namespace detail {

/// A hint for each CVODE failure a user can act on.
template <class CompiledOnUse = void>
[[nodiscard]] const char* cvode_hint(int flag) noexcept {
  switch (flag) {
    case CV_TOO_MUCH_WORK:
      return "too many internal steps: raise Options::max_steps, use Method::bdf for a stiff problem, or the "
             "solution may blow up in finite time";
    case CV_TOO_MUCH_ACC:
      return "the tolerances cannot be met in double precision: loosen rtol/atol";
    case CV_ERR_FAILURE:
      return "the error test failed repeatedly with |h| at its minimum: a singularity, a discontinuity or a "
             "finite-time blow-up near this time";
    case CV_CONV_FAILURE:
      return "the Newton iteration failed repeatedly with |h| at its minimum: a singularity near this time, "
             "a "
             "wrong Jacobian, or a stiff problem run with functional iteration";
    case CV_LSETUP_FAIL:
    case CV_LSOLVE_FAIL:
      return "the Jacobian or the Newton matrix could not be evaluated or factorized";
    case CV_RHSFUNC_FAIL:
    case CV_FIRST_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR:
      return "the right-hand side returned non-finite values repeatedly";
    case CV_TOO_CLOSE:
      return "the output time is too close to the initial time";
    default:
      return "see the CVODE documentation of this flag";
  }
}

template <int N, class Result, class F>
void record_failure(Result& r, const CvodeIntegrator<N, F>& cv, int flag, const char* func) {
  r.status = Status::integration_failure;
  r.cvode_flag = flag;
  r.t_reached = cv.time();
  r.message = ::ctrlkit::detail::concat(func, ": CVODE failed with ", cvode_flag_name(flag), " (", flag,
                                        ") at t = ", cv.time(), ": ", cvode_hint(flag));
  if (!cv.cvode_message().empty())
    r.message += ::ctrlkit::detail::concat(" [CVODE: ", cv.cvode_message(), "]");
}

template <class CompiledOnUse = void>
void validate_grid(std::span<const double> grid, const char* func) {
  CTRLKIT_REQUIRE(grid.size() >= 2, func, "grid: expected at least 2 times, got ", grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    CTRLKIT_REQUIRE(std::isfinite(grid[k]), func, "grid[", k, "] is not finite");
    if (k > 0)
      CTRLKIT_REQUIRE(grid[k] > grid[k - 1], func, "grid must increase strictly; grid[", k, "] = ", grid[k],
                      " <= grid[", k - 1, "] = ", grid[k - 1]);
  }
}

/// Appends the state `x` to a trajectory's samples, converting a fixed-size state to the samples'
/// (dynamic) size entry by entry: a loop of known trip count, where Eigen's dynamic-size copy kernel
/// makes GCC 12 at -O3 -march=native report a false -Warray-bounds on the fixed-size source.
template <class Sample, int N>
void append_sample(std::vector<Sample>& samples, const Vector<double, N>& x) {
  if constexpr (std::is_same_v<Sample, Vector<double, N>>) {
    samples.push_back(x);
  } else {
    Sample& y = samples.emplace_back(x.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) y(i) = x(i);
  }
}

/// What the output loop does with a sample, as its per-sample hook decides.
enum class SampleAction {
  keep,           ///< Record the sample and go on.
  keep_and_stop,  ///< Record the sample, then stop (the hook has set the status and message).
  drop_and_stop,  ///< Stop without recording it (the hook has set the status and message).
};

/// The per-sample hook of `integrate`: keeps every sample.
struct KeepEverySample {
  template <class X>
  SampleAction operator()(double /*t*/, const X& /*x*/) const noexcept {
    return SampleAction::keep;
  }
};

/// The output loop of every integration on a grid of output times. CVODE takes its own steps
/// (`CV_ONE_STEP`, never past `grid.back()`), and every output time inside the step just taken is
/// interpolated there (`CvodeIntegrator::interpolate`): one `CVode` call per internal step, however
/// fine the grid. The samples are those of one `CV_NORMAL` call per output time (the same steps,
/// the same interpolating polynomial).
///
/// `Options::max_steps` limits the internal steps between two output times, as CVODE's own mxstep
/// does per `CV_NORMAL` call (CVODE does not count in `CV_ONE_STEP` mode, so the loop does): when
/// `max_steps` steps have not reached the next output time, the loop stops with `CV_TOO_MUCH_WORK`
/// at the last step taken.
///
/// `on_sample(t, x)` sees each output sample before it is recorded and returns a `SampleAction`;
/// when it stops the loop it has set `r.status` and `r.message` itself. On a CVODE failure the state
/// where CVODE stopped becomes the last sample (if it is later than the last one and finite), and
/// `r` carries the flag and the diagnostic message (`record_failure`).
/// \param cv integrator at `(grid[0], x0)`, with `r.t`/`r.x` holding that first sample.
/// \param grid output times, strictly increasing, validated.
/// \param r the result: `t`, `x`, `status`, `cvode_flag`, `t_reached`, `message` are written.
/// \param on_sample the per-sample hook.
/// \param func the public function's name, for messages.
template <int N, class F, class Result, class OnSample>
void run_output_loop(CvodeIntegrator<N, F>& cv, std::span<const double> grid, Result& r, OnSample&& on_sample,
                     const char* func) {
  const double tf = grid.back();
  const long max_steps = cv.options().max_steps;
  r.t_reached = grid[0];
  std::size_t k = 1;
  long steps_since_output = 0;
  while (k < grid.size()) {
    // The output time matters to CVODE only for its first-step estimate, as in CV_NORMAL mode.
    const int flag =
        steps_since_output < max_steps ? cv.advance(grid[k], tf, /*one_step=*/true) : CV_TOO_MUCH_WORK;
    r.cvode_flag = flag;
    if (flag < 0) {
      if (cv.time() > r.t.back() && cv.state().allFinite()) {
        r.t.push_back(cv.time());
        append_sample(r.x, cv.state());
      }
      record_failure(r, cv, flag, func);
      r.t_reached = r.t.back();
      return;
    }
    ++steps_since_output;
    if (grid[k] > cv.time()) continue;
    steps_since_output = 0;
    for (; k < grid.size() && grid[k] <= cv.time(); ++k) {
      const Vector<double, N> x = grid[k] == cv.time() ? cv.state() : cv.interpolate(grid[k]);
      const SampleAction action = on_sample(grid[k], x);
      if (action == SampleAction::drop_and_stop) return;
      r.t.push_back(grid[k]);
      append_sample(r.x, x);
      r.t_reached = grid[k];
      if (action == SampleAction::keep_and_stop) return;
    }
  }
}

}  // namespace detail

/// `count` equally spaced times from `t0` to `tf` (both included).
/// \throws ctrlkit::invalid_argument if `count < 2`, t0 or tf is not finite, `tf <= t0`, or tf - t0
/// overflows.
template <class CompiledOnUse = void>
[[nodiscard]] std::vector<double> time_grid(double t0, double tf, int count) {
  // tf - t0 must be finite too: an overflowing span made the times Inf and NaN (t0 + inf * 0).
  CTRLKIT_REQUIRE(count >= 2 && std::isfinite(t0) && std::isfinite(tf) && tf > t0 && std::isfinite(tf - t0),
                  "ctrlkit::simulation::time_grid",
                  "need count >= 2 and finite t0 < tf with a finite span tf - t0, got count = ", count,
                  ", t0 = ", t0, ", tf = ", tf);
  std::vector<double> g(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) g[static_cast<std::size_t>(k)] = t0 + (tf - t0) * k / (count - 1);
  g.back() = tf;
  return g;
}

/// Integrates `dx/dt = F(t, x)` from `x(grid[0]) = x0` and returns the states at every time of `grid`.
/// CVODE takes its own steps and the output times are interpolated inside them (one `CVode` call per
/// internal step, not per output time), never stepping past `grid.back()`; the samples are those of
/// one `CV_NORMAL` call per output time. `options.max_steps` bounds the steps between two output times.
/// \param rhs right-hand side `F(t, x)`; templated on the scalar for AD Jacobians, else difference quotients.
/// \param x0 initial state (n entries, finite).
/// \param grid output times, strictly increasing, at least two; `grid[0]` is the initial time.
/// \param options method, iteration, Jacobian source and tolerances (defaults: BDF, Newton, AD, 1e-3 / 1e-6).
/// \return the samples, status and statistics (see `Trajectory` for the failure policy).
/// \throws ctrlkit::invalid_argument for a bad grid, x0 or options; rethrows exceptions thrown by `rhs`.
template <int N, class F>
requires OdeRhs<F, N>
[[nodiscard]] Trajectory<N> integrate(const F& rhs, const Vector<double, N>& x0, std::span<const double> grid,
                                      const Options& options = {}) {
  constexpr const char* func = "ctrlkit::simulation::integrate";
  detail::validate_grid(grid, func);
  CvodeIntegrator<N, const F&> cv(rhs, grid[0], x0, options);
  Trajectory<N> r;
  r.jacobian_by_ad = cv.jacobian_by_ad();
  r.t.reserve(grid.size());
  r.x.reserve(grid.size());
  r.t.push_back(grid[0]);
  r.x.push_back(x0);
  detail::run_output_loop(cv, grid, r, detail::KeepEverySample{}, func);
  r.stats = cv.statistics();
  return r;
}

/// Integrates `dx/dt = F(t, x)` from `x(t0) = x0` to `tf` and returns the state after every internal
/// CVODE step (CVODE's own step selection: the cheapest faithful record of the solution).
/// \return samples at `t0`, every internal step that advanced the time, and `tf` (CVODE stops exactly
/// there); on a failure, the state where CVODE stopped if it is later than the last sample and finite.
/// \param rhs right-hand side `F(t, x)`.
/// \param t0 initial time.
/// \param x0 initial state.
/// \param tf final time (> t0).
/// \param options integrator options.
/// \throws ctrlkit::invalid_argument for `tf <= t0`, a bad x0 or options; rethrows exceptions thrown by
/// `rhs`.
template <int N, class F>
requires OdeRhs<F, N>
[[nodiscard]] Trajectory<N> integrate_steps(const F& rhs, double t0, const Vector<double, N>& x0, double tf,
                                            const Options& options = {}) {
  constexpr const char* func = "ctrlkit::simulation::integrate_steps";
  CTRLKIT_REQUIRE(std::isfinite(tf) && tf > t0, func, "need a finite tf > t0, got t0 = ", t0, ", tf = ", tf);
  CvodeIntegrator<N, const F&> cv(rhs, t0, x0, options);
  Trajectory<N> r;
  r.jacobian_by_ad = cv.jacobian_by_ad();
  r.t.push_back(t0);
  r.x.push_back(x0);
  while (cv.time() < tf) {
    const int flag = cv.advance(tf, tf, true);
    r.cvode_flag = flag;
    if (flag < 0) {
      // As run_output_loop: the state where CVODE stopped only if it is later and finite.
      if (cv.time() > r.t.back() && cv.state().allFinite()) {
        r.t.push_back(cv.time());
        r.x.push_back(cv.state());
      }
      detail::record_failure(r, cv, flag, func);
      r.t_reached = r.t.back();
      break;
    }
    // Near a finite escape CVODE can take steps with t + h == t ("t + h = t" warnings): the times must
    // still increase, so such a step adds no sample.
    if (cv.time() > r.t.back()) {
      r.t.push_back(cv.time());
      r.x.push_back(cv.state());
    }
  }
  if (r.ok()) r.t_reached = cv.time();
  r.stats = cv.statistics();
  return r;
}

}  // namespace ctrlkit::simulation
