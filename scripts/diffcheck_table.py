#!/usr/bin/python3
"""Job list and result table of scripts/diffcheck.sh (docs/results/diffcheck.md).

diffcheck_table.py jobs DATA RES OGPOE REF_DIR [--configs c1,c2] [--families f1,f2]
    one job per line: "<tool>\t<result file>\t<command>", the reference's jobs first
diffcheck_table.py table DATA RES [--configs ...]
    the table (markdown) from the result files

Configurations (flags added to the stream's own --dim/--M/--lambda/--batch/--init):
  paper     nothing else: the paper's method (ogpoe-stream gets --config paper: its own default
            is the default configuration since issue 14)
  zhyper    --freeze z,hyper --hyper H --inducing Z  (ogpoe-stream also with --jitter 0:
            row "zhyper/j0"; the reference's posterior jitter is 0 when cond(K_zz) <= 1e8)
  hyper     --freeze hyper --hyper H --inducing Z
  it200     both with --max-iter 200 (the reference's default cap) and ogpoe --max-evals 400
  issue11   ogpoe-stream only: --shared-after W --fusion-nearest 3 (W = 1000 for the 21-D
            streams, which also use lambda 2; W = 200 for the others)
  std       SARCOS first 1,000 rows, raw file, --standardize (each tool's convention)
  default   ogpoe-stream only: --config default, no --lambda (OgpoeConfig's defaults)
"""
import json
import math
import os
import shlex
import sys

import numpy as np

CONFIGS = ["paper", "zhyper", "hyper", "it200", "issue11", "std", "default"]


def load(data):
    with open(os.path.join(data, "manifest.json")) as f:
        return json.load(f)


def base_args(s, train=None, test=None):
    return ["--train", train or s["train"], "--test", test or s["test"], "--dim", str(s["dim"]),
            "--M", str(s["M"]), "--lambda", str(s["lam"]), "--batch", str(s["batch"]),
            "--init", str(s["init"]), "--seed", str(s["seed"])]


def variants(s, cfg, data):
    """[(tool, tag, args)] of one stream and configuration."""
    b = base_args(s)
    H = ",".join(repr(float(h)) for h in s["hyper"])
    out = []
    if cfg == "paper":
        out += [("ogpoe", "", b), ("ref", "", b)]
    elif cfg == "zhyper":
        f = ["--freeze", "z,hyper", "--hyper", H, "--inducing", s["inducing"]]
        out += [("ogpoe", "", b + f), ("ogpoe", "j0", b + f + ["--jitter", "0"]),
                ("ref", "", b + f)]
    elif cfg == "hyper":
        f = ["--freeze", "hyper", "--hyper", H, "--inducing", s["inducing"]]
        out += [("ogpoe", "", b + f), ("ref", "", b + f)]
    elif cfg == "it200":
        out += [("ogpoe", "", b + ["--max-iter", "200", "--max-evals", "400"]),
                ("ref", "", b + ["--max-iter", "200"])]
    elif cfg == "issue11":
        if s["dim"] > 2:
            bb = base_args(dict(s, lam=2.0))
            out += [("ogpoe", "", bb + ["--shared-after", "1000", "--fusion-nearest", "3"])]
        else:
            out += [("ogpoe", "", b + ["--shared-after", "200", "--fusion-nearest", "3"])]
    elif cfg == "default":
        # ogpoe-stream's default configuration (OgpoeConfig's defaults): no --lambda, no model flag.
        i = b.index("--lambda")
        out += [("ogpoe", "", b[:i] + b[i + 2:] + ["--config", "default"])]
    elif cfg == "std":
        if s["name"] == "sarcos1000":
            bb = base_args(s, os.path.join(data, "sarcos1000raw_train.csv"),
                           os.path.join(data, "sarcos1000raw_test.csv")) + ["--standardize"]
            out += [("ogpoe", "", bb), ("ref", "", bb)]
    return out


def result_path(res, cfg, s, tool, tag):
    return os.path.join(res, cfg, f"{s['name']}.{tool}{'.' + tag if tag else ''}")


def jobs(data, res, ogpoe, ref_dir, configs, families):
    here = os.path.dirname(os.path.abspath(__file__))
    lines = []
    for cfg in configs:
        os.makedirs(os.path.join(res, cfg), exist_ok=True)
        for s in load(data):
            if families and s["family"] not in families:
                continue
            for tool, tag, args in variants(s, cfg, data):
                rp = result_path(res, cfg, s, tool, tag)
                a = list(args)
                if cfg in ("zhyper", "hyper"):
                    a += ["--predictions", rp + ".pred.csv"]
                if tool == "ogpoe":
                    # The paper's algorithm unless the configuration names another: without
                    # --config ogpoe-stream runs its default configuration (issue 14).
                    if "--config" not in a:
                        a += ["--config", "paper"]
                    cmd = [ogpoe] + a + ["--quiet"]
                else:
                    cmd = [sys.executable, os.path.join(here, "diffcheck_ref.py"), ref_dir] + a
                lines.append((tool, rp + ".json", " ".join(shlex.quote(c) for c in cmd)))
    lines.sort(key=lambda l: l[0] != "ref")  # slow jobs first
    for l in lines:
        print("\t".join(l))


def read(path):
    try:
        with open(path) as f:
            last = [l for l in f.read().splitlines() if l.strip()][-1]
        return json.loads(last)
    except (OSError, IndexError, ValueError):
        return None


def fmt(v, p=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    if isinstance(v, (int, np.integer)):
        return str(v)
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e4 or a < 1e-3:
        return f"{v:.{p-1}e}"
    return f"{v:.{p}g}"


def hyp(h):
    if not h:
        return "–"
    if len(h) > 5:  # D = 21: sf2, median l, sn2
        return f"{fmt(h[0])}, ℓ~{fmt(float(np.median(h[1:-1])))}, {fmt(h[-1])}"
    return ", ".join(fmt(x) for x in h)


def rel_pred(a, b):
    try:
        A = np.loadtxt(a, delimiter=",", ndmin=2)
        B = np.loadtxt(b, delimiter=",", ndmin=2)
    except (OSError, ValueError):
        return None
    R = A.shape[1] // 2
    ma, mb = A[:, :R], B[:, :R]
    va, vb = A[:, R:], B[:, R:]
    dm = np.abs(ma - mb).max() / max(np.sqrt((mb ** 2).mean()), 1e-300)
    dv = (np.abs(va - vb) / np.abs(vb)).max()
    return max(dm, dv)


def rel_F(a, b):
    if not a or not b or len(a) != len(b):
        return None
    return max(abs(x - y) / max(abs(y), 1.0) for x, y in zip(a, b))


def table(data, res, configs):
    man = load(data)
    fams = []
    for s in man:
        if s["family"] not in fams:
            fams.append(s["family"])
    print("| stream | config | tool | RMSE median | nMSE median | worst RMSE (seed) | K median "
          "| θ₁ after first batch | θ₁ after last batch | F of batches 1–3 (seed 0) "
          "| max rel. diff pred / F vs ref | seeds |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for cfg in configs:
        for fam in fams:
            ss = [s for s in man if s["family"] == fam]
            tools = []
            for s in ss[:1]:
                tools = [(t, tag) for t, tag, _ in variants(s, cfg, data)]
            for tool, tag in tools:
                rows = []
                for s in ss:
                    r = read(result_path(res, cfg, s, tool, tag) + ".json")
                    if r is not None:
                        rows.append((s, r))
                if not rows:
                    continue
                rm = [r["rmse"][0] for _, r in rows]
                nm = [r["nmse"][0] for _, r in rows]
                K = [r["experts"] for _, r in rows]
                w = int(np.argmax(rm))
                r0 = rows[0][1]
                F3 = ", ".join(fmt(x, 5) for x in r0.get("free_energy", [])[:3])
                diff = ""
                if tool == "ogpoe" and cfg in ("zhyper", "hyper"):
                    dp, dF = [], []
                    for s, r in rows:
                        rr = read(result_path(res, cfg, s, "ref", "") + ".json")
                        p = rel_pred(result_path(res, cfg, s, tool, tag) + ".pred.csv",
                                     result_path(res, cfg, s, "ref", "") + ".pred.csv")
                        if p is not None:
                            dp.append(p)
                        f = rel_F(r.get("free_energy"), rr.get("free_energy") if rr else None)
                        if f is not None:
                            dF.append(f)
                    diff = f"{fmt(max(dp) if dp else None, 2)} / {fmt(max(dF) if dF else None, 2)}"
                name = "ogpoe-stream" if tool == "ogpoe" else "reference"
                print(f"| {fam} | {cfg}{'/' + tag if tag else ''} | {name} | {fmt(float(np.median(rm)))} "
                      f"| {fmt(float(np.median(nm)))} | {fmt(rm[w])} ({rows[w][0]['seed']}) "
                      f"| {fmt(float(np.median(K)), 3)} | {hyp(r0.get('hyper_first'))} "
                      f"| {hyp(r0.get('hyper_last'))} | {F3} | {diff} | {len(rows)} |")


def main():
    cmd = sys.argv[1]
    args = sys.argv[2:]
    configs, families = CONFIGS, []
    rest = []
    i = 0
    while i < len(args):
        if args[i] == "--configs":
            configs = args[i + 1].split(",")
            i += 2
        elif args[i] == "--families":
            families = args[i + 1].split(",")
            i += 2
        else:
            rest.append(args[i])
            i += 1
    if cmd == "jobs":
        jobs(rest[0], rest[1], rest[2], rest[3], configs, families)
    elif cmd == "table":
        table(rest[0], rest[1], configs)
    else:
        sys.exit("usage: diffcheck_table.py jobs|table ...")


if __name__ == "__main__":
    main()
