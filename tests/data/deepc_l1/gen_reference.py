#!/usr/bin/python3
"""Reference solutions of l1-regularised DeePC problems, independent of ctrlkit.

The problem (docs/predictive-control.md, "DeePC"): with the depth-(T_ini + N) Hankel blocks Up, Yp,
Uf, Yf of the experiment (u_d, y_d) in ../qp/deepc (ud.txt, yd.txt),

    minimise   sum_k ||y_k - r_k||^2_Q + ||u_k||^2_R + lambda_g ||g||_1 + pen(sigma)
    subject to Up g = u_ini,  Yp g - sigma = y_ini,  u_min <= u = Uf g <= u_max,  y = Yf g,

with pen(sigma) = lambda_y ||sigma||_1 or lambda_y ||sigma||_2^2.

Method: (1) the epigraph form (bounding variables -t <= g <= t, -s <= sigma <= s, cost
lambda_g 1't + lambda_y 1's) solved by CVXOPT's primal-dual interior point method (solvers.qp);
(2) an exact finish: the support and signs of g and sigma and the active input bounds read off the
interior-point point, and the equality-constrained QP on that guess solved by one dense KKT solve;
(3) the KKT conditions of the l1 problem checked on the result (stationarity with subgradients,
feasibility, multiplier signs, complementarity). The finished point is kept only if it passes them
and agrees with the interior-point point; the script fails otherwise.

Run from the repository root:  /usr/bin/python3 tests/data/deepc_l1/gen_reference.py
Writes tests/data/deepc_l1/<case>/ (u_plan, y_plan, g, sigma_y, cost, kkt) for every case below.
"""
import os
import sys

import numpy as np
import cvxopt
from cvxopt import matrix, solvers

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "qp", "deepc")

# name: (samples of the experiment used, T_ini, N, slack penalty, lambda_g, lambda_y)
CASES = {
    "large_l1g_l2slack": (200, 4, 20, "l2", 1.0, 1000.0),
    "large_l1g_l1slack": (200, 4, 20, "l1", 1.0, 1000.0),
    "small_l1g_l2slack": (100, 4, 10, "l2", 1.0, 1000.0),
    "small_l1g_l1slack": (100, 4, 10, "l1", 1.0, 1000.0),
}


def load(name):
    return np.loadtxt(os.path.join(DATA, name), ndmin=2)


def hankel(s, L):
    """Block Hankel matrix of depth L; block row i, column j is sample i + j."""
    T, m = s.shape
    cols = T - L + 1
    H = np.empty((L * m, cols))
    for i in range(L):
        H[i * m:(i + 1) * m, :] = s[i:i + cols, :].T
    return H


def problem(case):
    T, tini, N, slack, lam_g, lam_y = CASES[case]
    ud = load("ud.txt")[:T]
    yd = load("yd.txt")[:T]
    m, p = ud.shape[1], yd.shape[1]
    L = tini + N
    Hu, Hy = hankel(ud, L), hankel(yd, L)
    pr = dict(
        Up=Hu[:tini * m], Uf=Hu[tini * m:], Yp=Hy[:tini * p], Yf=Hy[tini * p:],
        uini=load("uini.txt").ravel(), yini=load("yini.txt").ravel(),
        r=load("r.txt").ravel()[:N * p], Q=load("Qy.txt"), R=load("Ru.txt"),
        umin=load("umin.txt").ravel()[:N * m], umax=load("umax.txt").ravel()[:N * m],
        slack=slack, lam_g=lam_g, lam_y=lam_y, N=N, m=m, p=p, tini=tini)
    pr["Qbar"] = np.kron(np.eye(N), pr["Q"])
    pr["Rbar"] = np.kron(np.eye(N), pr["R"])
    return pr


def smooth_part(pr):
    """f(w) = 1/2 w'Pw + q'w + c over w = (g, sigma): the quadratic terms of the objective."""
    Uf, Yf, Qb, Rb, r = pr["Uf"], pr["Yf"], pr["Qbar"], pr["Rbar"], pr["r"]
    ng, ns = Uf.shape[1], pr["Yp"].shape[0]
    P = np.zeros((ng + ns, ng + ns))
    P[:ng, :ng] = 2.0 * (Yf.T @ Qb @ Yf + Uf.T @ Rb @ Uf)
    if pr["slack"] == "l2":
        P[ng:, ng:] = 2.0 * pr["lam_y"] * np.eye(ns)
    q = np.zeros(ng + ns)
    q[:ng] = -2.0 * Yf.T @ Qb @ r
    return P, q, float(r @ Qb @ r)


def equalities(pr):
    ng, ns = pr["Up"].shape[1], pr["Yp"].shape[0]
    E = np.block([[pr["Up"], np.zeros((pr["Up"].shape[0], ns))], [pr["Yp"], -np.eye(ns)]])
    return E, np.concatenate([pr["uini"], pr["yini"]])


def objective(pr, w):
    ng = pr["Up"].shape[1]
    P, q, c = smooth_part(pr)
    g, s = w[:ng], w[ng:]
    J = 0.5 * w @ P @ w + q @ w + c + pr["lam_g"] * np.abs(g).sum()
    if pr["slack"] == "l1":
        J += pr["lam_y"] * np.abs(s).sum()
    return J


def interior_point(pr):
    """Epigraph form in x = (g, sigma, t[, s]) solved by cvxopt.solvers.qp."""
    P0, q0, _ = smooth_part(pr)
    E, b = equalities(pr)
    Uf = pr["Uf"]
    ng, ns = Uf.shape[1], pr["Yp"].shape[0]
    l1s = pr["slack"] == "l1"
    n = ng + ns + ng + (ns if l1s else 0)
    P = np.zeros((n, n))
    P[:ng + ns, :ng + ns] = P0
    q = np.zeros(n)
    q[:ng + ns] = q0
    q[ng + ns:ng + ns + ng] = pr["lam_g"]
    if l1s:
        q[ng + ns + ng:] = pr["lam_y"]
    G, h = [], []
    I = np.eye(n)
    for i in range(ng):  # g_i - t_i <= 0, -g_i - t_i <= 0
        G += [I[i] - I[ng + ns + i], -I[i] - I[ng + ns + i]]
        h += [0.0, 0.0]
    if l1s:
        for i in range(ns):
            G += [I[ng + i] - I[2 * ng + ns + i], -I[ng + i] - I[2 * ng + ns + i]]
            h += [0.0, 0.0]
    for i in range(Uf.shape[0]):
        row = np.zeros(n)
        row[:ng] = Uf[i]
        G += [row, -row]
        h += [pr["umax"][i], -pr["umin"][i]]
    A = np.zeros((E.shape[0], n))
    A[:, :ng + ns] = E
    solvers.options.update(show_progress=False, abstol=1e-13, reltol=1e-13, feastol=1e-13,
                           maxiters=200, refinement=2)
    sol = solvers.qp(matrix(P), matrix(q), matrix(np.array(G)), matrix(np.array(h)), matrix(A), matrix(b))
    x = np.array(sol["x"]).ravel()
    return x[:ng + ns], sol


def finish(pr, w_ip, tol):
    """Equality-constrained QP on the support/sign/active-bound guess of w_ip, solved exactly; the
    guess is corrected (primal-dual active set) until the KKT conditions of the l1 problem hold."""
    ng, ns = pr["Up"].shape[1], pr["Yp"].shape[0]
    n = ng + ns
    l1 = np.zeros(n, dtype=bool)  # components with an l1 term
    l1[:ng] = True
    l1[ng:] = pr["slack"] == "l1"
    lam = np.where(np.arange(n) < ng, pr["lam_g"], pr["lam_y"])
    # sgn_i in {-1, 0, +1}: the sign of w_i, 0 = held at zero.
    sgn = np.where(l1, np.sign(w_ip) * (np.abs(w_ip) > tol), 0.0)
    u = pr["Uf"] @ w_ip[:ng]
    side = np.where(u >= pr["umax"] - tol, 1, np.where(u <= pr["umin"] + tol, -1, 0))
    for passes in range(1, 51):
        w, nu, mu, gz, info = eqp(pr, sgn, l1, side)
        changed = False
        uw = pr["Uf"] @ w[:ng]
        for i in range(n):
            if not l1[i]:
                continue
            if sgn[i] == 0 and abs(gz[i]) > lam[i] * (1 + 1e-12):  # subgradient out of [-lam, lam]
                sgn[i] = -np.sign(gz[i])
                changed = True
            elif sgn[i] != 0 and np.sign(w[i]) != sgn[i]:  # crossed zero
                sgn[i] = 0
                changed = True
        for i in range(len(uw)):
            if side[i] == 0 and uw[i] > pr["umax"][i] + 1e-12:
                side[i], changed = 1, True
            elif side[i] == 0 and uw[i] < pr["umin"][i] - 1e-12:
                side[i], changed = -1, True
            elif side[i] == 1 and mu[i] < 0 or side[i] == -1 and mu[i] > 0:
                side[i], changed = 0, True
        if not changed:
            info["active_set_passes"] = passes
            return w, nu, mu, info
    raise RuntimeError("finish: the active set did not settle")


def eqp(pr, sgn, l1, side):
    P, q, _ = smooth_part(pr)
    E, b = equalities(pr)
    Uf = pr["Uf"]
    ng, ns = Uf.shape[1], pr["Yp"].shape[0]
    n = ng + ns
    lam = np.where(np.arange(n) < ng, pr["lam_g"], pr["lam_y"])
    lin = q + lam * sgn
    zero = [i for i in range(n) if l1[i] and sgn[i] == 0]
    up = [i for i in range(len(side)) if side[i] == 1]
    lo = [i for i in range(len(side)) if side[i] == -1]
    C = [E]
    d = [b]
    if zero:
        C.append(np.eye(n)[zero])
        d.append(np.zeros(len(zero)))
    act = up + lo
    if act:
        Ca = np.zeros((len(act), n))
        Ca[:, :ng] = Uf[act]
        C.append(Ca)
        d.append(np.concatenate([pr["umax"][up], pr["umin"][lo]]))
    C = np.vstack(C)
    d = np.concatenate(d)
    k = C.shape[0]
    K = np.block([[P, C.T], [C, np.zeros((k, k))]])
    rhs = np.concatenate([-lin, d])
    sol = np.linalg.solve(K, rhs)
    for _ in range(3):  # iterative refinement
        sol += np.linalg.solve(K, rhs - K @ sol)
    w = sol[:n]
    w[zero] = 0.0  # exactly: they are held at 0 by unit rows, solved to about 1e-17
    # Multipliers in the sign convention grad + E'nu + Uf'mu + subgradient terms = 0.
    mult = sol[n:]
    ne = E.shape[0]
    nu = mult[:ne]
    mu = np.zeros(Uf.shape[0])
    mu[act] = mult[ne + len(zero):]
    gz = P @ w + q + E.T @ nu  # gradient of the smooth Lagrangian: -gz_i is the subgradient term
    gz[:ng] += Uf.T @ mu
    # Uniqueness of w: the Hessian on the null space of C is positive definite.
    Z = null_space(C)
    red = Z.T @ P @ Z if Z.shape[1] else np.zeros((0, 0))
    min_eig = float(np.linalg.eigvalsh(red).min()) if red.size else float("inf")
    return w, nu, mu, gz, dict(active_bounds=len(act), kkt_cond=float(np.linalg.cond(K)),
                               reduced_hessian_min_eig=min_eig)


def null_space(C):
    U, S, Vt = np.linalg.svd(C)
    rank = int((S > 1e-10 * S.max()).sum())
    return Vt[rank:].T


def kkt(pr, w, nu, mu):
    """Residuals of the KKT conditions of the l1 problem at (w, nu, mu)."""
    P, q, _ = smooth_part(pr)
    E, b = equalities(pr)
    Uf = pr["Uf"]
    ng, ns = Uf.shape[1], pr["Yp"].shape[0]
    grad = P @ w + q + E.T @ nu
    grad[:ng] += Uf.T @ mu
    # Stationarity: -grad_i in lambda * d|w_i| (the subgradient of the l1 terms; = 0 where no l1 term).
    stat = np.zeros_like(w)
    for i in range(ng + ns):
        lam = pr["lam_g"] if i < ng else (pr["lam_y"] if pr["slack"] == "l1" else 0.0)
        wi, gi = w[i], grad[i]
        if lam == 0.0 or wi != 0.0 and abs(wi) > 1e-14:
            stat[i] = gi + lam * np.sign(wi) if lam else gi
        else:
            stat[i] = max(0.0, abs(gi) - lam)
    u = Uf @ w[:ng]
    feas = max(np.abs(E @ w - b).max(), max(0.0, (u - pr["umax"]).max()), max(0.0, (pr["umin"] - u).max()))
    # mu_i > 0 only at the upper bound, < 0 only at the lower bound (complementarity); a bound with
    # the wrong sign of multiplier would be dropped by an active-set method.
    comp = 0.0
    sign = 0.0
    for i in range(len(mu)):
        if mu[i] > 0:
            comp = max(comp, mu[i] * (pr["umax"][i] - u[i]))
            if u[i] < pr["umax"][i] - 1e-9:  # not at the upper bound: would need mu_i <= 0
                sign = max(sign, mu[i])
        elif mu[i] < 0:
            comp = max(comp, -mu[i] * (u[i] - pr["umin"][i]))
            if u[i] > pr["umin"][i] + 1e-9:
                sign = max(sign, -mu[i])
    scale = max(1.0, np.abs(q).max(), np.abs(P @ w).max())
    return dict(stationarity=float(np.abs(stat).max()), stationarity_relative=float(np.abs(stat).max() / scale),
                primal_feasibility=float(feas), complementarity=float(comp), multiplier_sign=float(sign))


def write(path, v):
    np.savetxt(path, np.atleast_1d(v), fmt="%.17g")


def main():
    for case in CASES:
        pr = problem(case)
        ng = pr["Up"].shape[1]
        w_ip, sol = interior_point(pr)
        w, nu, mu, info = finish(pr, w_ip, 1e-7)
        res = kkt(pr, w, nu, mu)
        u_ip, u = pr["Uf"] @ w_ip[:ng], pr["Uf"] @ w[:ng]
        info.update(res)
        info.update(ipm_status=sol["status"], ipm_iterations=sol["iterations"],
                    ipm_gap=float(sol["gap"]), ipm_vs_finish_u=float(np.abs(u - u_ip).max()),
                    ipm_vs_finish_cost=float(objective(pr, w) - objective(pr, w_ip)),
                    columns=ng, support_g=int((w[:ng] != 0).sum()), support_sigma=int((w[ng:] != 0).sum()))
        # The KKT conditions are sufficient for this convex problem: they certify the finished point.
        # The interior point stalls at a duality gap of about 1e-6 (objective ~1e3), hence its
        # distance of 1e-6 to 2e-5 in u (the finished point moves a component of 3e-8 off zero); the
        # finished point must agree with it to that level and not cost more.
        ok = (res["stationarity_relative"] < 1e-11 and res["primal_feasibility"] < 1e-11
              and res["complementarity"] < 1e-11 and res["multiplier_sign"] == 0.0
              and info["ipm_vs_finish_u"] < 1e-4 and info["ipm_vs_finish_cost"] <= 1e-9 * abs(objective(pr, w))
              and info["reduced_hessian_min_eig"] > 0.0)
        out = os.path.join(HERE, case)
        os.makedirs(out, exist_ok=True)
        write(os.path.join(out, "u_plan.txt"), u)
        write(os.path.join(out, "y_plan.txt"), pr["Yf"] @ w[:ng])
        write(os.path.join(out, "g.txt"), w[:ng])
        write(os.path.join(out, "sigma_y.txt"), w[ng:])
        write(os.path.join(out, "cost.txt"), objective(pr, w))
        with open(os.path.join(out, "kkt.txt"), "w") as f:
            for k in sorted(info):
                f.write(f"{k} {info[k]}\n")
        print(case, "ok" if ok else "FAILED", info)
        if not ok:
            sys.exit(1)
    print("numpy", np.__version__, "cvxopt", cvxopt.__version__)


if __name__ == "__main__":
    main()
