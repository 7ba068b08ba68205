#!/usr/bin/python3
"""Converts a MATLAB v5 .mat matrix (e.g. the GPML book's sarcos_inv.mat, sarcos_inv_test.mat) to
the header-less CSV that ogpoe-sarcos reads: one row per line, every double in its shortest
round-trip decimal form (parses back bit-identically), gzip with mtime 0 when OUT ends in .gz.

    /usr/bin/python3 sim/sarcos/mat_to_csv.py sarcos_inv.mat DATA/sarcos/sarcos_inv_train.csv.gz
    /usr/bin/python3 sim/sarcos/mat_to_csv.py sarcos_inv_test.mat DATA/sarcos/sarcos_inv_test.csv.gz

Without --var the file must hold exactly one 2-D numeric variable.
"""
import argparse
import gzip
import io
import sys

import numpy as np
import scipy.io


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("mat")
    ap.add_argument("out")
    ap.add_argument("--var", help="variable name (default: the only 2-D numeric variable)")
    ap.add_argument("--cols", type=int, default=0, help="expected column count (0: any)")
    a = ap.parse_args()
    try:
        d = scipy.io.loadmat(a.mat)
    except Exception as e:  # scipy raises several types for a bad file
        sys.exit(f"mat_to_csv: cannot read {a.mat} as MATLAB v5: {e}")
    names = [k for k, v in d.items() if not k.startswith("__") and isinstance(v, np.ndarray)
             and v.ndim == 2 and np.issubdtype(v.dtype, np.number)]
    if a.var:
        if a.var not in names:
            sys.exit(f"mat_to_csv: {a.mat} has no 2-D numeric variable '{a.var}' (has {names})")
        name = a.var
    elif len(names) == 1:
        name = names[0]
    else:
        sys.exit(f"mat_to_csv: {a.mat} holds {len(names)} 2-D numeric variables {names}: pass --var")
    m = np.asarray(d[name], dtype=np.float64)
    if a.cols and m.shape[1] != a.cols:
        sys.exit(f"mat_to_csv: '{name}' is {m.shape[0]} x {m.shape[1]}, expected {a.cols} columns")
    buf = io.StringIO()
    for row in m:
        buf.write(",".join(repr(float(x)) for x in row))
        buf.write("\n")
    data = buf.getvalue().encode()
    if a.out.endswith(".gz"):
        with open(a.out, "wb") as f, gzip.GzipFile(fileobj=f, mode="wb", mtime=0, filename="") as g:
            g.write(data)
    else:
        with open(a.out, "wb") as f:
            f.write(data)
    print(f"mat_to_csv: {a.mat}:{name} {m.shape[0]} x {m.shape[1]} -> {a.out}")


if __name__ == "__main__":
    main()
