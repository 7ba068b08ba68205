# F and dF at identical inputs: ours (dump) vs the reference's torch autograd; then SciPy from the same start.
import sys, json, math
import numpy as np, torch, scipy.optimize
import os
sys.path.insert(0, os.environ.get("OGPOE_REF_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../../shared/tools/ogpoe_ref")))
import ogpoe_ref as R
d = json.load(open(sys.argv[1]))
M = len(d["Za"]); Za = np.array(d["Za"]).reshape(M, 1)
Pa = np.array(d["Pa"]).reshape(M, M, order="F"); Ha = np.array(d["Ha"]).reshape(M, 1)
old = R.OldTerms(Za, Ha, Pa, 0.0, 2.0 * d["const_a"], 0.0)
oldt = R.make_old(old)
X = torch.tensor(np.array(d["X"]).reshape(-1, 1)); Y = torch.tensor(np.array(d["Y"]).reshape(-1, 1))
th0 = np.array(d["theta0"]); Z0 = np.array(d["Z0"]).reshape(M, 1)
def FG(v, jitter=None):
    vt = torch.tensor(v, dtype=R.DT, requires_grad=True)
    F = R.bound_terms(vt[:3], vt[3:].reshape(M, 1), X, Y, oldt, jitter=jitter)
    F.backward()
    return float(F), vt.grad.numpy().copy()
v0 = np.concatenate([th0, Z0.ravel()])
F, g = FG(v0)
print("F ours %.12g  ref %.12g  diff %.3g" % (d["F0_eval"], F, d["F0_eval"] - F))
print("dF/dtheta ours", np.array(d["grad0_theta"]), "\n          ref ", g[:3])
print("dF/dZ max abs diff", np.abs(np.array(d["grad0_Z"]) - g[3:]).max(), " max |g|", np.abs(g[3:]).max())
print("cond Pa eig", np.linalg.eigvalsh(Pa)[[0, -1]], " n", len(d["X"]))
n = len(d["X"])
tr = np.array(d["traj"])
print("ours traj (F, sf2, ell, sn2) status", d["traj_status"], "iters", d["traj_iter"], "evals", len(tr))
for r in tr[:: max(1, len(tr) // 15)]: print("  F %.6g  sf2 %.4g ell %.4g sn2 %.4g" % (r[0], *np.exp(r[1:])))
print("  last F %.6g  sf2 %.4g ell %.4g sn2 %.4g" % (tr[-1][0], *np.exp(tr[-1][1:])), " best F", tr[:, 0].max())
lam = d["lam"]
bh = [(math.log(0.01), math.log(100)), (math.log(1e-3), math.log(2 * lam)), (math.log(1e-6), math.log(10))]
for scale, maxit in ((1.0, 30), (1.0 / n, 30), (1.0, 200), (1.0/n, 200)):
    hist = []
    def fun(v):
        F, g = FG(v); hist.append((F, *np.exp(v[:3])))
        return -F * scale, -g * scale
    res = scipy.optimize.minimize(fun, v0, jac=True, method="L-BFGS-B", bounds=bh + [(None, None)] * M,
                                  options={"maxiter": maxit, "maxfun": 60 if maxit == 30 else 15000})
    h = np.array(hist)
    print("scipy scale %.3g maxit %d: nit %d nfev %d msg %s  F %.6g  sf2 %.4g ell %.4g sn2 %.4g" % (
        scale, maxit, res.nit, res.nfev, res.message, -res.fun / scale, *np.exp(res.x[:3])))
