#!/usr/bin/python3
"""Reference results of SciPy's L-BFGS-B (the Fortran v3.0 code) on the ogpoe L-BFGS-B test suite.

Writes scipy_reference.inc next to this script: one row per (problem, starting point) with SciPy's
evaluation and iteration counts, its final f, and the optimum f* the C++ tests check against
(analytic where known; otherwise the exact KKT point of a convex quadratic from a bounded
least-squares active-set solve, or a tightly converged SciPy run started from SciPy's answer).

The problems, starting points and bounds here must stay identical to problems.hpp.
Run:  /usr/bin/python3 tests/lib/lbfgsb_reference/generate.py
"""
import datetime
import os
import platform
import sys

import numpy as np
import scipy
from scipy.optimize import lsq_linear, minimize

INF = np.inf
MAXITER = 2000  # same limits as the C++ suite (kSuiteOptions)
MAXFUN = 5000


# ---- objectives (value, gradient) -------------------------------------------------------------
def rosenbrock(x):
    a = x[1:] - x[:-1] ** 2
    b = 1.0 - x[:-1]
    g = np.zeros_like(x)
    g[:-1] += -400.0 * a * x[:-1] - 2.0 * b
    g[1:] += 200.0 * a
    return float(np.sum(100.0 * a * a + b * b)), g


def driver1(x):
    # Example of the reference distribution (driver1.f): 4 [ (x1-1)^2/4 + sum (x_i - x_{i-1}^2)^2 ].
    t = x[1:] - x[:-1] ** 2
    f = 4.0 * (0.25 * (x[0] - 1.0) ** 2 + np.sum(t * t))
    g = np.zeros_like(x)
    g[0] = 2.0 * (x[0] - 1.0)
    g[1:] += 8.0 * t
    g[:-1] += -16.0 * x[:-1] * t
    return float(f), g


def powell(x):
    f = 0.0
    g = np.zeros_like(x)
    for k in range(0, len(x), 4):
        a, b, c, d = x[k:k + 4]
        t1, t2, t3, t4 = a + 10 * b, c - d, b - 2 * c, a - d
        f += t1 ** 2 + 5 * t2 ** 2 + t3 ** 4 + 10 * t4 ** 4
        g[k] = 2 * t1 + 40 * t4 ** 3
        g[k + 1] = 20 * t1 + 4 * t3 ** 3
        g[k + 2] = 10 * t2 - 8 * t3 ** 3
        g[k + 3] = -10 * t2 - 40 * t4 ** 3
    return float(f), g


def beale(x):
    u, v = x
    f = 0.0
    g = np.zeros(2)
    for k, c in enumerate((1.5, 2.25, 2.625), start=1):
        r = c - u + u * v ** k
        f += r * r
        g[0] += 2 * r * (v ** k - 1)
        g[1] += 2 * r * u * k * v ** (k - 1)
    return float(f), g


def wood(x):
    x1, x2, x3, x4 = x
    f = (100 * (x2 - x1 ** 2) ** 2 + (1 - x1) ** 2 + 90 * (x4 - x3 ** 2) ** 2 + (1 - x3) ** 2
         + 10.1 * ((x2 - 1) ** 2 + (x4 - 1) ** 2) + 19.8 * (x2 - 1) * (x4 - 1))
    g = np.array([
        -400 * x1 * (x2 - x1 ** 2) - 2 * (1 - x1),
        200 * (x2 - x1 ** 2) + 20.2 * (x2 - 1) + 19.8 * (x4 - 1),
        -360 * x3 * (x4 - x3 ** 2) - 2 * (1 - x3),
        180 * (x4 - x3 ** 2) + 20.2 * (x4 - 1) + 19.8 * (x2 - 1),
    ])
    return float(f), g


def trid(x):
    f = np.sum((x - 1) ** 2) - np.sum(x[1:] * x[:-1])
    g = 2 * (x - 1)
    g[1:] -= x[:-1]
    g[:-1] -= x[1:]
    return float(f), g


def helical(x):
    x1, x2, x3 = x
    th = np.arctan2(x2, x1) / (2 * np.pi)
    r = np.hypot(x1, x2)
    f = 100 * ((x3 - 10 * th) ** 2 + (r - 1) ** 2) + x3 ** 2
    dth1 = -x2 / (2 * np.pi * r * r)
    dth2 = x1 / (2 * np.pi * r * r)
    g = np.array([
        100 * (2 * (x3 - 10 * th) * (-10 * dth1) + 2 * (r - 1) * x1 / r),
        100 * (2 * (x3 - 10 * th) * (-10 * dth2) + 2 * (r - 1) * x2 / r),
        200 * (x3 - 10 * th) + 2 * x3,
    ])
    return float(f), g


def styblinski(x):
    return float(0.5 * np.sum(x ** 4 - 16 * x ** 2 + 5 * x)), 0.5 * (4 * x ** 3 - 32 * x + 5)


def tridiag(n, diag):
    return np.diag(np.full(n, diag)) - np.diag(np.ones(n - 1), 1) - np.diag(np.ones(n - 1), -1)


class Quadratic:
    """f = 1/2 x'Ax - b'x."""

    def __init__(self, A, b):
        self.A, self.b = A, b

    def __call__(self, x):
        Ax = self.A @ x
        return float(0.5 * x @ Ax - self.b @ x), Ax - self.b

    def exact(self, lo, up):
        """Exact minimiser over the box: fixed variables eliminated, then BVLS on R x ~ R^-T b."""
        n = len(self.b)
        fixed = lo == up
        x = np.where(fixed, lo, 0.0)
        fr = ~fixed
        A = self.A[np.ix_(fr, fr)]
        b = self.b[fr] - self.A[np.ix_(fr, fixed)] @ lo[fixed]
        R = np.linalg.cholesky(A).T
        target = np.linalg.solve(R.T, b)
        sol = lsq_linear(R, target, bounds=(lo[fr], up[fr]), method="bvls", tol=1e-15)
        x[fr] = sol.x
        assert n == len(x)
        return x


def q_degenerate():
    n = 10
    A = tridiag(n, 4.0)
    target = np.array([0.0, 0.5, 1.0, 0.0, 0.25, 1.0, 0.0, 0.75, 0.0, 1.0])
    return Quadratic(A, A @ target), target


def q_fixed():
    n = 10
    A = tridiag(n, 3.0)
    b = np.array([np.cos(0.9 * i) * 4.0 for i in range(n)])
    return Quadratic(A, b)


def q_large(n):
    A = tridiag(n, 2.5)
    b = np.array([3.0 * np.sin(0.7 * i) + 0.5 for i in range(n)])
    return Quadratic(A, b)


def q_diag(n, decades):
    a = np.array([10.0 ** (decades * i / (n - 1)) for i in range(n)])
    c = np.array([np.cos(1.3 * i) * 2.0 for i in range(n)])
    A = np.diag(a)
    return Quadratic(A, A @ c), c


def alternating(n):
    return np.array([-1.2 if i % 2 == 0 else 1.0 for i in range(n)])


def full(n, v):
    return np.full(n, float(v))


# ---- the suite: (name, objective, x0, lower, upper, f_star or None) ------------------------------
def cases():
    c = []
    c.append(("rosen2_free", rosenbrock, np.array([-1.2, 1.0]), full(2, -INF), full(2, INF), 0.0))
    c.append(("rosen2_free_far", rosenbrock, np.array([2.0, -2.0]), full(2, -INF), full(2, INF),
              0.0))
    c.append(("rosen2_upper_active", rosenbrock, np.array([-1.2, 1.0]), full(2, -INF),
              np.array([0.5, INF]), 0.25))
    c.append(("rosen2_start_outside", rosenbrock, np.array([3.0, 3.0]), np.array([-2.0, -1.0]),
              np.array([0.5, 2.0]), 0.25))
    c.append(("rosen2_start_on_bound", rosenbrock, np.array([0.5, -1.0]), np.array([-1.0, -1.0]),
              np.array([0.5, 1.0]), 0.25))
    c.append(("rosen10_free", rosenbrock, alternating(10), full(10, -INF), full(10, INF), 0.0))
    c.append(("rosen10_box", rosenbrock, alternating(10), full(10, -2.0), full(10, 0.7), None))
    c.append(("rosen100_free", rosenbrock, alternating(100), full(100, -INF), full(100, INF), 0.0))
    up100 = np.array([0.8 if i % 2 == 0 else INF for i in range(100)])
    c.append(("rosen100_box", rosenbrock, alternating(100), full(100, -INF), up100, None))
    lo25 = np.array([1.0 if i % 2 == 0 else -100.0 for i in range(25)])
    c.append(("driver1_25", driver1, full(25, 3.0), lo25, full(25, 100.0), 0.0))
    c.append(("powell4_free", powell, np.array([3.0, -1.0, 0.0, 1.0]), full(4, -INF), full(4, INF),
              0.0))
    c.append(("powell20_free", powell, np.tile([3.0, -1.0, 0.0, 1.0], 5), full(20, -INF),
              full(20, INF), 0.0))
    c.append(("powell4_box", powell, np.array([3.0, -1.0, 0.0, 1.0]),
              np.array([0.1, -INF, -INF, -INF]), np.array([100.0, INF, INF, INF]), None))
    c.append(("beale_free", beale, np.array([1.0, 1.0]), full(2, -INF), full(2, INF), 0.0))
    c.append(("beale_box", beale, np.array([1.0, 1.0]), full(2, -4.5), full(2, 2.5), None))
    c.append(("beale_start_outside", beale, np.array([5.0, -1.0]), np.array([0.0, 0.0]),
              np.array([3.5, 1.0]), 0.0))
    # From the classic (-3, -1, -3, -1) both solvers stall near the non-optimal stationary region
    # (f ~ 7.88); this start reaches the minimiser.
    c.append(("wood_free", wood, np.array([-3.0, 1.0, -3.0, 1.0]), full(4, -INF), full(4, INF),
              0.0))
    c.append(("wood_box", wood, np.array([-3.0, -1.0, -3.0, -1.0]), full(4, -10.0), full(4, 0.8),
              None))
    c.append(("trid6_free", trid, full(6, 0.0), full(6, -INF), full(6, INF), -50.0))
    c.append(("trid10_domain", trid, full(10, 0.0), full(10, -100.0), full(10, 100.0), -210.0))
    qt = Quadratic(tridiag(10, 2.0), 2 * np.ones(10))  # Trid as a quadratic (for f*)
    lo, up = full(10, -100.0), full(10, 20.0)
    c.append(("trid10_upper_active", trid, full(10, 0.0), lo, up, qt(qt.exact(lo, up))[0]
              + 10.0))
    q, target = q_degenerate()
    c.append(("quad10_degenerate", q, full(10, 0.5), full(10, 0.0), full(10, 1.0), q(target)[0]))
    q = q_fixed()
    lo = np.array([-1.0, 0.3, -1.0, -1.0, -0.5, -0.5, -1.0, 2.0, -1.0, -1.0])
    up = np.array([1.0, 0.3, 1.0, 1.0, -0.5, 1.0, 1.0, 2.0, 1.0, 1.0])
    c.append(("quad10_fixed", q, full(10, 0.0), lo, up, q(q.exact(lo, up))[0]))
    q = q_large(1000)
    lo, up = full(1000, -1.0), full(1000, 1.0)
    c.append(("quad1000_box", q, full(1000, 0.0), lo, up, q(q.exact(lo, up))[0]))
    q, _ = q_diag(20, 3.0)
    lo, up = full(20, -1.0), full(20, 1.5)
    c.append(("quad20_start_outside", q, full(20, 5.0), lo, up, q(q.exact(lo, up))[0]))
    q, _ = q_diag(50, 4.0)
    c.append(("quad50_illcond_free", q, full(50, 0.0), full(50, -INF), full(50, INF),
              q(np.linalg.solve(q.A, q.b))[0]))
    c.append(("helical3_free", helical, np.array([-1.0, 0.0, 0.0]), full(3, -INF), full(3, INF),
              0.0))
    c.append(("styblinski10_box", styblinski, full(10, 0.0), full(10, -5.0), full(10, 5.0),
              None))
    return c


def tight_optimum(fun, x, lo, up):
    """f* by a tightly converged L-BFGS-B run from SciPy's own answer (for nonconvex problems)."""
    b = list(zip(lo, up))
    best = None
    for _ in range(5):
        r = minimize(fun, x, jac=True, method="L-BFGS-B", bounds=b,
                     options=dict(ftol=0.0, gtol=1e-13, maxiter=100000, maxfun=200000, maxcor=30))
        x = r.x
        best = r.fun if best is None else min(best, r.fun)
    return best


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    rows = []
    for name, fun, x0, lo, up, fstar in cases():
        bounds = list(zip(lo, up))
        r = minimize(fun, x0, jac=True, method="L-BFGS-B", bounds=bounds,
                     options=dict(maxiter=MAXITER, maxfun=MAXFUN))  # defaults: m=10, pgtol=1e-5, factr=1e7
        if fstar is None:
            fstar = min(tight_optimum(fun, r.x, lo, up), r.fun)
        rows.append((name, len(x0), r.nfev, r.nit, r.fun, fstar, r.message))
        print(f"{name:24s} n={len(x0):5d} nfev={r.nfev:4d} nit={r.nit:4d} f={r.fun:.10g} "
              f"f*={fstar:.10g} {r.message}")
    out = os.path.join(here, "scipy_reference.inc")
    with open(out, "w") as fh:
        fh.write("// Generated by tests/lib/lbfgsb_reference/generate.py -- do not edit.\n")
        fh.write(f"// scipy {scipy.__version__}, numpy {np.__version__}, "
                 f"python {platform.python_version()}, {platform.machine()}\n")
        fh.write(f"// date {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}"
                 f", command: /usr/bin/python3 tests/lib/lbfgsb_reference/generate.py\n")
        fh.write("// scipy.optimize.minimize(method='L-BFGS-B', jac=True) with maxcor=10, gtol=1e-5,\n")
        fh.write(f"// ftol=factr*eps (factr=1e7), maxiter={MAXITER}, maxfun={MAXFUN}, maxls=20.\n")
        fh.write("// {name, n, scipy nfev, scipy nit, scipy f, f_star}  // scipy message\n")
        for name, n, nfev, nit, f, fstar, msg in rows:
            fh.write(f'{{"{name}", {n}, {nfev}, {nit}, {f!r}, {fstar!r}}},  // {msg}\n')
    print("wrote", out, file=sys.stderr)


if __name__ == "__main__":
    main()
