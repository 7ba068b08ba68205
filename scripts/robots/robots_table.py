#!/usr/bin/env python3
"""Tables for docs/results/robots.md from `ogpoe-sarcos --json` files.

usage: robots_table.py summary FILE.json...   one row per (set, stream variant)
       robots_table.py lambda FILE.json...    the lambda x M table (variants ending +lamX[+m20])
Each row: held-out nMSE (configured fusion), K, capacity hits, prequential nMSE, update
median/p99 ms, training CPU s; the linear least-squares and exact-GP baselines of the same set.
"""
import json
import re
import sys


def load(paths):
    """Rows of every file; each baseline row gets the torque of its file's streams ("joints")."""
    rows = []
    for p in paths:
        with open(p) as f:
            part = [json.loads(line) for line in f if line.strip().startswith("{")]
        joints = next((r["joints"] for r in part if r.get("kind") == "stream"), [1])
        for r in part:
            if r.get("kind") == "baseline":
                r["joints"] = joints
        rows += part
    return rows


def baselines(rows):
    """Per set and torque."""
    out = {}
    for r in rows:
        if r.get("kind") == "baseline":
            key = f"{r['set']} τ{','.join(map(str, r['joints']))}"
            out.setdefault(key, {})[r["name"]] = r["scores"]["nmse_held"][0]
    return out


def first_fusion(r):
    name, s = next(iter(r["fusion"].items()))
    return name, s["nmse_held"][0], s["nmse_all"][0]


def summary(rows):
    base = baselines(rows)
    print("| set | torque | variant | held-out nMSE | all-rows nMSE | K | capacity hits | "
          "prequential nMSE (N_new 100) | update ms median / p99 | train CPU s | "
          "linear LS | exact GP 2,000 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if r.get("kind") != "stream":
            continue
        fusion, held, allr = first_fusion(r)
        b = base.get(f"{r['set']} τ{','.join(map(str, r['joints']))}", {})
        ls = b.get("linear least squares")
        ex = b.get("exact GP 2000 random")
        print(f"| {r['set']} | {','.join(map(str, r['joints']))} | {r['name']} ({fusion}) | "
              f"{held:.4g} | {allr:.4g} | {r['K']} | {r['capacity_hits']} | "
              f"{r['prequential_nmse'][0]:.3g} | {r['update_ms']['median']:.1f} / "
              f"{r['update_ms']['p99']:.0f} | {r['train_cpu_seconds']:.1f} | "
              f"{ls:.4g} | " + (f"{ex:.4g}" if ex is not None else "–") + " |")


def lam_table(rows):
    base = baselines(rows)
    cells = {}
    lams = []
    for r in rows:
        if r.get("kind") != "stream":
            continue
        m = re.search(r"lam([0-9.]+)", r["name"])
        if not m:
            continue
        lam = float(m.group(1))
        if lam not in lams:
            lams.append(lam)
        stem = re.sub(r"\+lam[0-9.]+", "", r["name"]).replace("+m20", "")
        _, held, _ = first_fusion(r)
        sset = f"{r['set']} τ{','.join(map(str, r['joints']))}"
        cells[(sset, stem, r["M"], lam)] = (held, r["K"], r["capacity_hits"])
    lams.sort()
    print("| set | variant | M | " + " | ".join(f"λ {l:g}" for l in lams) + " | linear LS |")
    print("|---|---|---|" + "---|" * (len(lams) + 1))
    for key in sorted({(s, v, M) for (s, v, M, _) in cells}):
        s, v, M = key
        ls = base.get(s, {}).get("linear least squares")
        out = []
        for l in lams:
            c = cells.get((s, v, M, l))
            if c is None:
                out.append("–")
                continue
            mark = " **✗**" if ls is not None and c[0] > ls else ""
            out.append(f"{c[0]:.3g} (K {c[1]}{', hits ' + str(c[2]) if c[2] else ''}){mark}")
        print(f"| {s} | {v} | {M} | " + " | ".join(out) + f" | {ls:.3g} |")


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("summary", "lambda"):
        sys.exit(__doc__)
    rows = load(sys.argv[2:])
    summary(rows) if sys.argv[1] == "summary" else lam_table(rows)
