#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Cuts the test subsets of tests/data/pdefind/ out of the PDE-FIND reference data.

Usage: make_subsets.py SOURCE_DIR [DEST_DIR]
SOURCE_DIR holds the shared reference CSVs (NAME_x.csv, NAME_t.csv, NAME_u[_re|_im].csv: the grid, the
times, and the field with one row per grid point and one column per time). Each subset is a contiguous
block of grid points and times (so finite differences inside it equal those on the full grid), written
with 10 significant digits.
"""
import os
import sys

# name: (first x index, x count, first t index, t count, field files)
SUBSETS = {
    "burgers": (0, 256, 0, 51, ["u"]),
    "kdv": (0, 512, 0, 31, ["u"]),
    "schrodinger": (192, 128, 0, 41, ["u_re", "u_im"]),
}


def read(path):
    with open(path) as f:
        return [[float(v) for v in line.split(",")] for line in f if line.strip()]


def write(path, rows):
    with open(path, "w") as f:
        for r in rows:
            f.write(",".join("%.10g" % v for v in r) + "\n")


def main():
    src = sys.argv[1]
    dst = sys.argv[2] if len(sys.argv) > 2 else os.path.dirname(os.path.abspath(__file__))
    for name, (x0, nx, t0, nt, fields) in SUBSETS.items():
        x = read(os.path.join(src, name + "_x.csv"))
        t = read(os.path.join(src, name + "_t.csv"))
        write(os.path.join(dst, name + "_x.csv"), x[x0:x0 + nx])
        write(os.path.join(dst, name + "_t.csv"), t[t0:t0 + nt])
        for fld in fields:
            u = read(os.path.join(src, name + "_" + fld + ".csv"))
            write(os.path.join(dst, name + "_" + fld + ".csv"), [row[t0:t0 + nt] for row in u[x0:x0 + nx]])


if __name__ == "__main__":
    main()
