// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The QP benchmark families of ../shared/reference/qp (README there) as dense QPs: the condensed MPC
// QP and the DeePC QP, built from the raw data. Shared by tests/optimization and qp_bench.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ctrlkit::test_qp {

/// Reads a whitespace-separated matrix, one row a line; an empty matrix if the file is missing.
inline Eigen::MatrixXd read_matrix(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<double> row;
    double v = 0.0;
    while (ls >> v) row.push_back(v);
    if (!row.empty()) rows.push_back(row);
  }
  if (rows.empty()) return {};
  Eigen::MatrixXd M(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size() && j < rows[0].size(); ++j)
      M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
  return M;
}

inline Eigen::VectorXd read_vector(const std::filesystem::path& file) {
  const Eigen::MatrixXd M = read_matrix(file);
  return M.reshaped();  // a column file, or one row
}

/// A dense QP  min ½ zᵀPz + qᵀz  s.t. l ≤ Az ≤ u.
struct DenseQp {
  Eigen::MatrixXd P, A;
  Eigen::VectorXd q, l, u;
};

/// MPC data: x⁺ = Ax + Bu, cost Σ_{k<N} x_kᵀQx_k + u_kᵀRu_k + x_NᵀPx_N, box bounds on u_k and x_1..x_N.
struct MpcData {
  Eigen::MatrixXd A, B, Q, R, P;
  Eigen::VectorXd xmin, xmax, umin, umax;
  int N = 0;
  Eigen::MatrixXd x0seq;  // instances, one initial state a row
  Eigen::MatrixXd Uref;   // row k: u_0..u_{N-1} for x0seq row k
  Eigen::VectorXd objref;
  Eigen::VectorXd nactref;
  [[nodiscard]] bool empty() const { return A.size() == 0; }
};

/// Reads an mpc_* folder: the full reference (x0seq, Uref: 100 rows) or the test copy (x0, Uref0).
inline MpcData load_mpc(const std::filesystem::path& dir) {
  MpcData d;
  d.A = read_matrix(dir / "A.txt");
  if (d.A.size() == 0) return d;
  d.B = read_matrix(dir / "B.txt");
  d.Q = read_matrix(dir / "Q.txt");
  d.R = read_matrix(dir / "R.txt");
  d.P = read_matrix(dir / "P.txt");
  d.xmin = read_vector(dir / "xmin.txt");
  d.xmax = read_vector(dir / "xmax.txt");
  d.umin = read_vector(dir / "umin.txt");
  d.umax = read_vector(dir / "umax.txt");
  d.N = static_cast<int>(read_matrix(dir / "N.txt")(0, 0));
  if (std::filesystem::exists(dir / "x0seq.txt")) {
    d.x0seq = read_matrix(dir / "x0seq.txt");
    d.Uref = read_matrix(dir / "Uref.txt");
    d.objref = read_vector(dir / "objref.txt");
    d.nactref = read_vector(dir / "nactref.txt");
  } else {
    d.x0seq = read_vector(dir / "x0.txt").transpose();
    d.Uref = read_matrix(dir / "Uref0.txt");
    d.objref = read_vector(dir / "objref0.txt");
  }
  return d;
}

/// The condensed MPC QP in U = (u_0, ..., u_{N−1}): x_k = Aᵏx0 + Σ_{j<k} A^{k−1−j}Bu_j, so
/// X = (x_1..x_N) = Sx x0 + Su U and the cost is Uᵀ(SuᵀQ̄Su + R̄)U + 2 x0ᵀSxᵀQ̄Su U + const with
/// Q̄ = diag(Q, ..., Q, P). P = 2(SuᵀQ̄Su + R̄), q = 2 SuᵀQ̄Sx x0 (so the objective is the MPC cost
/// minus x0ᵀ(Q + SxᵀQ̄Sx)x0). Rows: U ∈ [umin, umax] (N nu rows), then x_1..x_N ∈ [xmin, xmax].
/// `Sx` and `Su` are returned for updating q and the bounds with a new x0.
struct CondensedMpc {
  DenseQp qp;
  Eigen::MatrixXd Sx, Su, F;  // q = F x0, F = 2 SuᵀQ̄Sx
  Eigen::VectorXd xlo, xhi;   // stacked state bounds
  int nx = 0, nu = 0, N = 0;

  /// q, l and u for the initial state x0.
  void set_x0(const Eigen::VectorXd& x0, Eigen::VectorXd& q, Eigen::VectorXd& l, Eigen::VectorXd& u) const {
    q.noalias() = F * x0;
    const Eigen::Index nX = Su.rows();
    l.tail(nX) = xlo;
    l.tail(nX).noalias() -= Sx * x0;
    u.tail(nX) = xhi;
    u.tail(nX).noalias() -= Sx * x0;
  }
};

inline CondensedMpc condense(const MpcData& d) {
  CondensedMpc c;
  const int nx = static_cast<int>(d.A.rows()), nu = static_cast<int>(d.B.cols()), N = d.N;
  c.nx = nx;
  c.nu = nu;
  c.N = N;
  c.Sx.resize(N * nx, nx);
  c.Su = Eigen::MatrixXd::Zero(N * nx, N * nu);
  Eigen::MatrixXd Ak = d.A;  // A^(k+1)
  for (int k = 0; k < N; ++k) {
    c.Sx.middleRows(k * nx, nx) = Ak;
    Ak = d.A * Ak;
  }
  for (int k = 0; k < N; ++k) {  // x_{k+1} = A x_k + B u_k: block (k, j) = A^(k−j) B
    Eigen::MatrixXd AB = d.B;
    for (int j = k; j >= 0; --j) {
      c.Su.block(k * nx, j * nu, nx, nu) = AB;
      AB = d.A * AB;
    }
  }
  Eigen::MatrixXd Qbar = Eigen::MatrixXd::Zero(N * nx, N * nx);
  for (int k = 0; k < N; ++k) Qbar.block(k * nx, k * nx, nx, nx) = (k == N - 1) ? d.P : d.Q;
  Eigen::MatrixXd Rbar = Eigen::MatrixXd::Zero(N * nu, N * nu);
  for (int k = 0; k < N; ++k) Rbar.block(k * nu, k * nu, nu, nu) = d.R;
  const Eigen::MatrixXd QSu = Qbar * c.Su;
  c.qp.P = 2.0 * (c.Su.transpose() * QSu + Rbar);
  c.qp.P = 0.5 * (c.qp.P + c.qp.P.transpose()).eval();
  c.F = 2.0 * QSu.transpose() * c.Sx;
  c.qp.A.resize(N * nu + N * nx, N * nu);
  c.qp.A << Eigen::MatrixXd::Identity(N * nu, N * nu), c.Su;
  c.qp.l.resize(N * nu + N * nx);
  c.qp.u.resize(N * nu + N * nx);
  c.xlo.resize(N * nx);
  c.xhi.resize(N * nx);
  for (int k = 0; k < N; ++k) {
    c.qp.l.segment(k * nu, nu) = d.umin;
    c.qp.u.segment(k * nu, nu) = d.umax;
    c.xlo.segment(k * nx, nx) = d.xmin;
    c.xhi.segment(k * nx, nx) = d.xmax;
  }
  c.qp.q.resize(N * nu);
  c.set_x0(d.x0seq.row(0).transpose(), c.qp.q, c.qp.l, c.qp.u);
  return c;
}

/// DeePC data (README of ../shared/reference/qp).
struct DeepcData {
  Eigen::MatrixXd Up, Yp, Uf, Yf, Qy, Ru;
  Eigen::VectorXd uini, yini, r, umin, umax, zref;
  double lambda_g = 0.0, lambda_y = 0.0, objref = 0.0;
  [[nodiscard]] bool empty() const { return Up.size() == 0; }
};

/// Block Hankel matrix of depth L of samples s (T x m, one sample a row): block row i, column j = s(i + j).
inline Eigen::MatrixXd block_hankel_rows(const Eigen::MatrixXd& s, int L) {
  const Eigen::Index m = s.cols(), cols = s.rows() - L + 1;
  Eigen::MatrixXd H(L * m, cols);
  for (int i = 0; i < L; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) H.block(i * m, j, m, 1) = s.row(i + j).transpose();
  return H;
}

/// Reads the deepc folder: the reference Hankel blocks, or (test copy) the signals ud, yd.
inline DeepcData load_deepc(const std::filesystem::path& dir, int Tini = 4, int N = 20) {
  DeepcData d;
  if (std::filesystem::exists(dir / "Up.txt")) {
    d.Up = read_matrix(dir / "Up.txt");
    d.Yp = read_matrix(dir / "Yp.txt");
    d.Uf = read_matrix(dir / "Uf.txt");
    d.Yf = read_matrix(dir / "Yf.txt");
  } else if (std::filesystem::exists(dir / "ud.txt")) {
    const Eigen::MatrixXd Hu = block_hankel_rows(read_matrix(dir / "ud.txt"), Tini + N);
    const Eigen::MatrixXd Hy = block_hankel_rows(read_matrix(dir / "yd.txt"), Tini + N);
    const Eigen::Index nu = Hu.rows() / (Tini + N), ny = Hy.rows() / (Tini + N);
    d.Up = Hu.topRows(nu * Tini);
    d.Uf = Hu.bottomRows(nu * N);
    d.Yp = Hy.topRows(ny * Tini);
    d.Yf = Hy.bottomRows(ny * N);
  } else {
    return d;
  }
  d.Qy = read_matrix(dir / "Qy.txt");
  d.Ru = read_matrix(dir / "Ru.txt");
  d.uini = read_vector(dir / "uini.txt");
  d.yini = read_vector(dir / "yini.txt");
  d.r = read_vector(dir / "r.txt");
  d.umin = read_vector(dir / "umin.txt");
  d.umax = read_vector(dir / "umax.txt");
  d.zref = read_vector(dir / "zref.txt");
  d.lambda_g = read_matrix(dir / "lambda_g.txt")(0, 0);
  d.lambda_y = read_matrix(dir / "lambda_y.txt")(0, 0);
  d.objref = read_matrix(dir / "objref.txt")(0, 0);
  return d;
}

/// The DeePC QP in z = (g, σ_y): cost ‖Yf g − r‖²_Q̄y + ‖Uf g‖²_R̄u + λg‖g‖² + λy‖σ_y‖² (P = 2 × its
/// Hessian, q = −2 YfᵀQ̄y r; the objective omits rᵀQ̄y r); rows Up g = uini, Yp g − σ_y = yini,
/// umin ≤ Uf g ≤ umax.
inline DenseQp deepc_qp(const DeepcData& d) {
  const Eigen::Index ng = d.Up.cols(), ns = d.Yp.rows(), N = d.Uf.rows() / d.Ru.rows();
  const Eigen::Index nu = d.Ru.rows(), ny = d.Qy.rows(), n = ng + ns;
  Eigen::MatrixXd Qbar = Eigen::MatrixXd::Zero(N * ny, N * ny), Rbar = Eigen::MatrixXd::Zero(N * nu, N * nu);
  for (Eigen::Index k = 0; k < N; ++k) {
    Qbar.block(k * ny, k * ny, ny, ny) = d.Qy;
    Rbar.block(k * nu, k * nu, nu, nu) = d.Ru;
  }
  DenseQp qp;
  qp.P = Eigen::MatrixXd::Zero(n, n);
  qp.P.topLeftCorner(ng, ng) = 2.0 * (d.Yf.transpose() * Qbar * d.Yf + d.Uf.transpose() * Rbar * d.Uf);
  qp.P.topLeftCorner(ng, ng).diagonal().array() += 2.0 * d.lambda_g;
  qp.P.bottomRightCorner(ns, ns).diagonal().setConstant(2.0 * d.lambda_y);
  qp.P = 0.5 * (qp.P + qp.P.transpose()).eval();
  qp.q = Eigen::VectorXd::Zero(n);
  qp.q.head(ng) = -2.0 * d.Yf.transpose() * Qbar * d.r;
  const Eigen::Index mu = d.Up.rows(), mf = d.Uf.rows();
  qp.A = Eigen::MatrixXd::Zero(mu + ns + mf, n);
  qp.A.topLeftCorner(mu, ng) = d.Up;
  qp.A.block(mu, 0, ns, ng) = d.Yp;
  qp.A.block(mu, ng, ns, ns) = -Eigen::MatrixXd::Identity(ns, ns);
  qp.A.bottomLeftCorner(mf, ng) = d.Uf;
  qp.l.resize(mu + ns + mf);
  qp.u.resize(mu + ns + mf);
  qp.l << d.uini, d.yini, d.umin;
  qp.u << d.uini, d.yini, d.umax;
  return qp;
}

}  // namespace ctrlkit::test_qp
