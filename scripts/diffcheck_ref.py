#!/usr/bin/python3
"""Runs the reference implementation (../shared/tools/ogpoe_ref/ogpoe_ref.py, not part of this
project) with ogpoe-stream's extra diffcheck fields. Usage:

  diffcheck_ref.py REF_DIR [ogpoe_ref.py arguments...]

Imports ogpoe_ref from REF_DIR, records per batch the summed free energy of the experts it
updated (ogpoe-stream's "free_energy" meaning; the reference's own per-expert list is kept as
"expert_free_energy") and the first expert's hyperparameters after the first and the last batch
(data units, "hyper_first" / "hyper_last"), and prints the reference's JSON line with those
fields. Nothing of the reference is changed or copied.
"""
import contextlib
import io
import json
import math
import sys

import numpy as np


def main():
    ref_dir = sys.argv[1]
    argv = sys.argv[2:]
    sys.path.insert(0, ref_dir)
    import ogpoe_ref as R  # noqa: E402

    a = R.parse_args(argv)
    # the reference's working units (its run(): --standardize uses the first n_init rows)
    D = a.dim
    tr = R.read_csv(a.train, "training")
    tcols = [D + 1] if a.targets is None else [int(s) for s in a.targets.split(",")]
    Xtr, Ytr = tr[:, :D], tr[:, [t - 1 for t in tcols]]
    n_init = min(a.init if a.init is not None else 2 * a.M, len(Xtr))
    xs, ys = np.ones(D), np.ones(len(tcols))
    if a.standardize:
        xs = Xtr[:n_init].std(axis=0)
        xs[xs <= 0] = 1.0
        ys = Ytr[:n_init].std(axis=0)
        ys[ys <= 0] = 1.0
    yv = float(np.mean(ys ** 2))

    def data_units(theta):
        th = np.asarray(theta, float)
        return [math.exp(th[0]) * yv] + list(np.exp(th[1:1 + D]) * xs) + [math.exp(th[1 + D]) * yv]

    rec = {"F": [], "hyper_first": None, "cur": 0.0}
    orig_fit = R.Expert.fit
    orig_init = R.OGPoE.init
    orig_add = R.OGPoE.add_batch

    def fit(self, *args, **kw):
        F = orig_fit(self, *args, **kw)
        rec["cur"] += F
        return F

    def init(self, *args, **kw):
        rec["cur"] = 0.0
        r = orig_init(self, *args, **kw)
        rec["F"].append(rec["cur"])
        rec["hyper_first"] = data_units(self.experts[0].theta)
        return r

    def add_batch(self, *args, **kw):
        rec["cur"] = 0.0
        r = orig_add(self, *args, **kw)
        rec["F"].append(rec["cur"])
        return r

    R.Expert.fit = fit
    R.OGPoE.init = init
    R.OGPoE.add_batch = add_batch
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        out, model = R.run(argv)
    out["expert_free_energy"] = out["free_energy"]
    out["free_energy"] = rec["F"]
    out["seed"] = a.seed
    out["hyper_first"] = rec["hyper_first"]
    out["hyper_last"] = data_units(model.experts[0].theta)
    out["expert_hyper"] = [data_units(e.theta) for e in model.experts]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
