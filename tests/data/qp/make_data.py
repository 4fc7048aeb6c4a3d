#!/usr/bin/env python3
"""Copy the small part of ../shared/reference/qp that the optimization tests need (plain python3).

Usage:  python3 make_data.py REFERENCE_QP_DIR OUTDIR

mpc_s, mpc_l: the model, weights and bounds, the first instance x0 and its reference input
trajectory (row 0 of Uref, written as Uref0.txt). deepc: the Hankel blocks Up, Yp, Uf, Yf are
block-Hankel matrices of one experiment (u_d, y_d), so only the signals are stored: u_d(t) and
y_d(t) are read back from the first block row (t < columns) and the last block row (the last L - 1
samples) of [Up; Uf] and [Yp; Yf], digit for digit; the test rebuilds the Hankel matrices from them.
"""
import os
import shutil
import sys

src, out = sys.argv[1], sys.argv[2]


def rows(path):
    with open(path) as f:
        return [line.split() for line in f if line.strip()]


def copy(fam, names):
    os.makedirs(os.path.join(out, fam), exist_ok=True)
    for n in names:
        shutil.copy(os.path.join(src, fam, n + ".txt"), os.path.join(out, fam, n + ".txt"))


for fam in ("mpc_s", "mpc_l"):
    copy(fam, ["A", "B", "Q", "R", "P", "N", "xmin", "xmax", "umin", "umax", "x0"])
    with open(os.path.join(src, fam, "Uref.txt")) as f:
        first = f.readline()
    with open(os.path.join(out, fam, "Uref0.txt"), "w") as f:
        f.write(first)
    with open(os.path.join(src, fam, "objref.txt")) as f:
        first = f.readline()
    with open(os.path.join(out, fam, "objref0.txt"), "w") as f:
        f.write(first)

copy("deepc", ["uini", "yini", "r", "Qy", "Ru", "lambda_g", "lambda_y", "umin", "umax", "zref", "objref"])
Tini, N = 4, 20
for sig, (p, fut), m in (("ud", ("Up", "Uf"), 2), ("yd", ("Yp", "Yf"), 2)):
    H = rows(os.path.join(src, "deepc", p + ".txt")) + rows(os.path.join(src, "deepc", fut + ".txt"))
    L, cols = Tini + N, len(H[0])
    assert len(H) == L * m
    samples = [[H[c][t] for c in range(m)] for t in range(cols)]  # block row 0: u(t), t < cols
    samples += [[H[(L - 1) * m + c][j] for c in range(m)] for j in range(cols - L + 1, cols)]
    with open(os.path.join(out, "deepc", sig + ".txt"), "w") as f:
        for s in samples:
            f.write(" ".join(s) + "\n")
    # check: every Hankel entry is the stored sample, as a string
    for i in range(L):
        for c in range(m):
            for j in range(cols):
                assert H[i * m + c][j] == samples[i + j][c]
print("written to", out)
