# Same old posterior, same batch, same theta0: the optimum reached from the greedy Z0 vs the reference's random starts.
import sys, json, math
import numpy as np, torch, scipy.optimize
import os
sys.path.insert(0, os.environ.get("OGPOE_REF_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../../shared/tools/ogpoe_ref")))
import ogpoe_ref as R
d = json.load(open(sys.argv[1])); maxit = int(sys.argv[2]) if len(sys.argv) > 2 else 200
M = len(d["Za"]); Za = np.array(d["Za"]).reshape(M, 1)
Pa = np.array(d["Pa"]).reshape(M, M, order="F"); Ha = np.array(d["Ha"]).reshape(M, 1)
oldt = R.make_old(R.OldTerms(Za, Ha, Pa, 0.0, 2.0 * d["const_a"], 0.0))
Xn = np.array(d["X"]).reshape(-1, 1)
X = torch.tensor(Xn); Y = torch.tensor(np.array(d["Y"]).reshape(-1, 1))
th0 = np.array(d["theta0"]); lam = d["lam"]
bh = [(math.log(0.01), math.log(100)), (math.log(1e-3), math.log(2 * lam)), (math.log(1e-6), math.log(10))]
def run(Z0):
    v0 = np.concatenate([th0, Z0.ravel()])
    def fun(v):
        vt = torch.tensor(v, dtype=R.DT, requires_grad=True)
        try:
            F = R.bound_terms(vt[:3], vt[3:].reshape(M, 1), X, Y, oldt)
        except R.FitError:
            return 1e300, np.zeros_like(v)
        F.backward(); return -float(F) / len(Xn), -vt.grad.numpy() / len(Xn)
    r = scipy.optimize.minimize(fun, v0, jac=True, method="L-BFGS-B", bounds=bh + [(None, None)] * M,
                                options={"maxiter": maxit, "maxfun": 2 * maxit})
    return -r.fun * len(Xn), np.exp(r.x[:3]), r.x[3:], r.nit
print("Za", np.round(np.sort(Za.ravel()), 3)); print("X range", Xn.min(), Xn.max())
Zg = np.array(d["Z0"]).reshape(M, 1); print("greedy Z0", np.round(np.sort(Zg.ravel()), 3))
F, t, Z, nit = run(Zg); print("greedy : F %.4f sf2 %.4g ell %.4g sn2 %.4g nit %d  Z %s" % (F, *t, nit, np.round(np.sort(Z), 2)))
for s in range(8):
    rng = np.random.default_rng(s); Z0 = Za.copy(); r = M - int(0.7 * M)
    io = rng.choice(M, size=r, replace=False); inew = rng.choice(len(Xn), size=r, replace=False); Z0[io] = Xn[inew]
    F, t, Z, nit = run(Z0); print("rand %d : F %.4f sf2 %.4g ell %.4g sn2 %.4g nit %d  Z %s" % (s, F, *t, nit, np.round(np.sort(Z), 2)))
def greedy(th, cand, first_new, reserved):
    sf2 = math.exp(th[0]); ell = math.exp(th[1])
    k = lambda a, b: sf2 * np.exp(-0.5 * (a - b) ** 2 / ell ** 2)
    res = np.full(len(cand), sf2); taken = np.zeros(len(cand), bool); L = np.zeros((M, len(cand))); Z = []
    for p in range(M):
        lo = first_new if p < reserved else 0
        idx = [i for i in range(lo, len(cand)) if not taken[i] and res[i] > 1e-10 * sf2]
        b = max(idx, key=lambda i: res[i]); taken[b] = True; Z.append(cand[b])
        L[p] = (k(cand[b], cand) - L[:p, b] @ L[:p]) / math.sqrt(res[b]); res -= L[p] ** 2
    return np.array(Z).reshape(M, 1)
cand = np.concatenate([Za.ravel(), Xn.ravel()])
for resv in (0, 1, 2, 3, 5):
    Z0 = greedy(th0, cand, M, resv)
    F, t, Z, nit = run(Z0); print("greedy reserve %d: F %.4f sf2 %.4g ell %.4g sn2 %.4g nit %d  Z0 %s Z %s" % (resv, F, *t, nit, np.round(np.sort(Z0.ravel()), 2), np.round(np.sort(Z), 2)))
