#!/usr/bin/python3
"""Plots Fig. 3 (lambda and M sweeps: RMSE and K) from ogpoe-sarcos --json output and prints
the Fig. 4 table as markdown.

    /usr/bin/python3 sim/sarcos/plot_sarcos.py RESULTS.jsonl OUTDIR
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def first_fusion(r):
    """The configured rule's scores (the first entry: 'gpoe', or 'gpoe@3' for nearest-n)."""
    name = next(iter(r["fusion"]))
    return name, r["fusion"][name]


def sweep_plot(rows, kind, key, xlabel, out, title):
    """One line per variant (paper, shared): RMSE on all / held-out test rows, and K."""
    sel = [r for r in rows if r.get("kind") == kind]
    if not sel:
        return False
    fig, ax = plt.subplots(figsize=(6.0, 3.9))
    ax2 = ax.twinx()
    for i, name in enumerate(sorted({r["name"] for r in sel})):
        pts = sorted((r[key], first_fusion(r)[1]["rmse_all"][0], first_fusion(r)[1]["rmse_held"][0],
                      r["K"], first_fusion(r)[0], r["lambda"]) for r in sel if r["name"] == name)
        x = [p[0] for p in pts]
        label = name.split("-")[-1]
        extra = f", lambda {pts[0][5]:g}" if key == "M" else ""
        c = f"C{i}"
        ax.plot(x, [p[1] for p in pts], "o-", color=c,
                label=f"{label} ({pts[0][4]}{extra}): RMSE all")
        ax.plot(x, [p[2] for p in pts], "s--", color=c, alpha=0.6, label=f"{label}: RMSE held-out")
        ax2.plot(x, [p[3] for p in pts], "^:", color=c, alpha=0.5, label=f"{label}: K")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("RMSE torque 1 [Nm]")
    ax2.set_ylabel("experts K (dotted)")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="best")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return True


def table(rows, set_name):
    print(f"\n#### {set_name}\n")
    print("| method | nMSE all | nMSE held-out | RMSE all | RMSE held-out | K | train s wall (CPU) | "
          "update ms med/p99/max | predict us med | prequential nMSE | sizeof |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if r.get("set") != set_name:
            continue
        if r["kind"] == "baseline" and len(r["scores"]["nmse_all"]) > 1:
            s = r["scores"]
            print(f"| {r['name']} nMSE per joint | " + " ".join(f"{v:.4f}" for v in s["nmse_all"]) +
                  " | " + " ".join(f"{v:.4f}" for v in s["nmse_held"]) +
                  f" | | | | {r['seconds']:.1f} | | | | |")
        elif r["kind"] == "baseline":
            s = r["scores"]
            print(f"| {r['name']} | {s['nmse_all'][0]:.4g} | {s['nmse_held'][0]:.4g} | "
                  f"{s['rmse_all'][0]:.3f} | {s['rmse_held'][0]:.3f} | | {r['seconds']:.1f} | | | | |")
        elif r["kind"] == "stream":
            u, p = r["update_ms"], r["predict_us"]
            for i, (fname, s) in enumerate(r["fusion"].items()):
                first = i == 0
                cpu = r.get("train_cpu_seconds")
                wall = f"{r['train_seconds']:.1f}" + (f" ({cpu:.1f})" if cpu is not None else "")
                cost = (f"{r['K']} | {wall} | {u['median']:.1f}/{u['p99']:.1f}/"
                        f"{u['max']:.1f} | {p['median']:.1f} | {r['prequential_nmse'][0]:.4f} | "
                        f"{r['sizeof'] / 1e6:.1f} MB" if first else " | | | | | ")
                print(f"| {r['name']} M={r['M']} lambda={r['lambda']:g} {fname} | "
                      f"{s['nmse_all'][0]:.4g} | {s['nmse_held'][0]:.4g} | {s['rmse_all'][0]:.3f} | "
                      f"{s['rmse_held'][0]:.3f} | {cost} |")
        elif r["kind"] == "joints7":
            s = first_fusion(r)[1]
            print(f"| {r['name']} (R=7 shared) nMSE per joint | " +
                  " ".join(f"{v:.4f}" for v in s["nmse_all"]) + " | " +
                  " ".join(f"{v:.4f}" for v in s["nmse_held"]) + f" | | | {r['K']} | "
                  f"{r['train_seconds']:.1f} | | | " +
                  " ".join(f"{v:.4f}" for v in r["prequential_nmse"]) + " | |")


QUOTED = [  # issue 6's values for real SARCOS: quoted, not measured by ogpoe-sarcos
    ("ISSGPR, 500 features, one pass (quoted from issue 6)", "0.0060", "0.56 ms per update, 17 us per prediction"),
    ("exact GP, 2,000 random points (quoted from issue 6)", "0.0076", ""),
    ("LWPR, 5 passes (quoted from issue 6)", "0.033", ""),
]


def quoted(set_name):
    if set_name != "sarcos_real":
        return
    for name, nmse, note in QUOTED:
        print(f"| {name} | {nmse} | | | | | | {note} | | | |")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = load(sys.argv[1])
    os.makedirs(sys.argv[2], exist_ok=True)
    for s in sorted({r["set"] for r in rows}):
        sub = [r for r in rows if r["set"] == s]
        if sweep_plot(sub, "sweep_lambda", "lambda", "lambda (M = 50)",
                      os.path.join(sys.argv[2], f"{s}_fig3_lambda.png"),
                      f"{s}: lambda sweep, M = 50, batches of 100, one pass"):
            print(f"wrote {s}_fig3_lambda.png")
        if sweep_plot(sub, "sweep_M", "M", "M inducing points (at each variant's best lambda)",
                      os.path.join(sys.argv[2], f"{s}_fig3_M.png"),
                      f"{s}: M sweep at the best lambda of each variant's sweep"):
            print(f"wrote {s}_fig3_M.png")
        table(rows, s)
        quoted(s)


if __name__ == "__main__":
    main()
