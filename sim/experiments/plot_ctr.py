#!/usr/bin/python3
"""Plots of the CTR experiments (the OGPoE paper's Fig. 6 and Fig. 7) from the CSV files that
`ogpoe-ctr-experiments --csv-dir DIR` writes:
  plot_ctr.py DIR OUTDIR  ->  OUTDIR/ctr_free_space.png, ctr_dynamic_load.png, ctr_experts.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

MODELS = [("ana", "analytical", "tab:red"), ("gp", "learned (OGPoE)", "tab:blue"),
          ("hyb", "hybrid", "tab:green")]


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def paths_and_errors(d, title, out, shade_contact=False):
    fig = plt.figure(figsize=(13, 8))
    views = [("x", "y"), ("x", "z")]
    for i, (a, b) in enumerate(views):
        ax = fig.add_subplot(2, 2, i + 1)
        ax.plot(d["meas_" + a], d["meas_" + b], ".", ms=2, color="k", label="measured (EM)")
        for key, name, col in MODELS:
            ax.plot(d[key + "_" + a], d[key + "_" + b], "-", lw=0.7, color=col, label=name)
        ax.set_xlabel(a + " [mm]")
        ax.set_ylabel(b + " [mm]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title("tip path, %s-%s view" % (a, b))
        if i == 0:
            ax.legend(fontsize=8)
    ax = fig.add_subplot(2, 1, 2)
    for key, name, col in MODELS:
        ax.plot(d["step"], d["err_" + key], lw=0.8, color=col, label=name)
    if shade_contact:
        c = d["contact"] > 0.5
        ax.fill_between(d["step"], 0, 1, where=c, transform=ax.get_xaxis_transform(),
                        color="0.85", label="obstacle contact")
    n1 = int(np.sum(d["pass"] == 0))
    ax.axvline(n1, color="0.4", ls="--", lw=0.8)
    ax.set_xlabel("step (dashed: start of pass 2)")
    ax.set_ylabel("|prediction - measurement| [mm]")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def experts(fs, dl, out):
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(fs["step"], fs["k_learned"], label="free space, learned")
    ax.plot(fs["step"], fs["k_hybrid"], "--", label="free space, hybrid")
    ax.plot(dl["step"], dl["k_learned"], label="dynamic load, learned")
    ax.plot(dl["step"], dl["k_hybrid"], "--", label="dynamic load, hybrid")
    ax.set_xlabel("step")
    ax.set_ylabel("experts K")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    src, dst = sys.argv[1], sys.argv[2]
    fs = load(src + "/free_space.csv")
    dl = load(src + "/dynamic_load.csv")
    paths_and_errors(fs, "CTR free space (Fig. 6-like)", dst + "/ctr_free_space.png")
    paths_and_errors(dl, "CTR dynamic load, obstacle on pass 1 (Fig. 7-like)",
                     dst + "/ctr_dynamic_load.png", shade_contact=True)
    experts(fs, dl, dst + "/ctr_experts.png")


if __name__ == "__main__":
    main()
