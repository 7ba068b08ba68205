# Per-update trajectory of the reference (issue 17 probe; not part of the project).
import sys, math, contextlib, io
import numpy as np
import os
sys.path.insert(0, os.environ.get("OGPOE_REF_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../../shared/tools/ogpoe_ref")))
import ogpoe_ref as R
argv = sys.argv[1:]
st = {"b": 0, "model": None}
of, oa, oi = R.Expert.fit, R.OGPoE.add_batch, R.OGPoE.init
def fit(self, X, Y, cfg, rng):
    th0 = self.theta.copy()
    F = of(self, X, Y, cfg, rng)
    m = st["model"]
    k = next((i for i, e in enumerate(m.experts) if e is self), -1) if m else 0
    t = np.exp(self.theta); t0 = np.exp(th0)
    print(f"batch {st['b']:2d} k {k:2d} n {len(X):2d} x [{X[0,0]:.3f},{X[-1,0]:.3f}] | sf2 {t0[0]:.4g} ell {t0[1]:.4g} sn2 {t0[2]:.4g} -> sf2 {t[0]:.4g} ell {t[1]:.4g} sn2 {t[2]:.4g} | F {F:.6g} it {self.last_nit}", file=sys.stderr)
    return F
def add_batch(self, X, Y):
    st["b"] += 1; st["model"] = self
    return oa(self, X, Y)
def init(self, *a, **k):
    st["model"] = self
    return oi(self, *a, **k)
R.Expert.fit, R.OGPoE.add_batch, R.OGPoE.init = fit, add_batch, init
out, model = R.run(argv)
