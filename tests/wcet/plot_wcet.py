#!/usr/bin/python3
"""Histograms of the WCET harness's raw samples (tests/wcet/harness.cpp) as PNGs.

usage: plot_wcet.py <results dir> <output dir>
Writes wcet_predict.png (both shapes, three conditions) and wcet_training.png.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(d, name):
    path = os.path.join(d, name + ".f32")
    return np.fromfile(path, dtype=np.float32) if os.path.exists(path) else None


def header(d):
    with open(os.path.join(d, "summary.csv")) as f:
        return f.readline().lstrip("# ").strip()


def hist(ax, data, label, unit_scale, unit):
    x = data.astype(np.float64) / unit_scale
    lo, hi = max(x.min(), 1e-3), x.max()
    bins = np.logspace(np.log10(lo), np.log10(hi * 1.001), 120)
    ax.hist(x, bins=bins, histtype="step", label=f"{label} (median {np.median(x):.3g}, "
            f"p99.9 {np.quantile(x, 0.999):.3g}, observed max {x.max():.3g} {unit})")
    ax.set_xscale("log")
    ax.set_yscale("log")


def main():
    src, dst = sys.argv[1], sys.argv[2]
    os.makedirs(dst, exist_ok=True)
    label = header(src)
    fig, axes = plt.subplots(2, 1, figsize=(11, 8))
    for ax, shape, title in ((axes[0], "sarcos", "predict D=21 M=50 R=1, K=16"),
                             (axes[1], "ctr", "predict D=6 M=25 R=3, K=16")):
        for cond in ("warm", "flushed", "noisy"):
            data = load(src, f"predict_{shape}_{cond}")
            if data is not None and data.size:
                hist(ax, data, f"{cond} n={data.size}", 1e3, "us")
        if shape == "sarcos":
            # The platform's own tail: a register-only spin of the warm predict's median duration.
            for cond in ("warm", "flushed"):
                data = load(src, f"control_spin_{cond}")
                if data is not None and data.size:
                    hist(ax, data, f"control spin, {cond} n={data.size}", 1e3, "us")
        ax.set_title(title)
        ax.set_xlabel("latency per call [us]")
        ax.set_ylabel("calls")
        ax.legend(fontsize=7)
    fig.suptitle("Observed latency (not a guarantee): " + label, fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(dst, "wcet_predict.png"), dpi=110)

    fig, axes = plt.subplots(3, 1, figsize=(11, 10))
    for ax, name, title in ((axes[0], "bound_eval_sarcos_warm", "one bound + gradient evaluation"),
                            (axes[1], "lbfgsb_work_between_evals",
                             "L-BFGS-B work between evaluations (iteration minus objective)"),
                            (axes[2], "full_update_sarcos_n100",
                             "one full update, D=21 M=50 N=100")):
        data = load(src, name)
        if data is not None and data.size:
            hist(ax, data, f"n={data.size}", 1e6, "ms")
        ax.set_title(title)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("count")
        ax.legend(fontsize=7)
    fig.suptitle("Observed (not a guarantee): " + label, fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(dst, "wcet_training.png"), dpi=110)


if __name__ == "__main__":
    main()
