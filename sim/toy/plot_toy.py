#!/usr/bin/python3
"""Fig. 2-like plot of the 1-D toy: each expert's mean and inducing points, the fused gPoE mean
+- 1 sigma, the data and the true sinc. Input: the CSVs written by `ogpoe-toy --plot-data DIR`.
Usage: plot_toy.py DIR OUT.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

d, out = sys.argv[1], sys.argv[2]
train = np.loadtxt(f"{d}/toy_train.csv", delimiter=",")
pred = np.genfromtxt(f"{d}/toy_predictions.csv", delimiter=",", names=True)
z = np.genfromtxt(f"{d}/toy_inducing.csv", delimiter=",", names=True)
experts = [n for n in pred.dtype.names if n.startswith("expert")]

fig, ax = plt.subplots(figsize=(9, 4.5))
ax.plot(train[:, 0], train[:, 1], ".", color="0.7", ms=3, label="training stream (sorted)")
ax.plot(pred["x"], pred["truth"], "k--", lw=1, label="sinc(x)")
colors = plt.cm.tab10(np.arange(len(experts)) % 10)
for k, name in enumerate(experts):
    ax.plot(pred["x"], pred[name], color=colors[k], lw=0.8, alpha=0.8)
    sel = z["expert"] == k
    ax.plot(z["z"][sel], z["mean_at_z"][sel], "x", color=colors[k], ms=6)
ax.plot(pred["x"], pred["mean"], "r", lw=2, label="OGPoE (gPoE) mean")
ax.fill_between(pred["x"], pred["mean"] - pred["std"], pred["mean"] + pred["std"], color="r",
                alpha=0.15, label="+- 1 sigma")
ax.set_ylim(-1.0, 1.6)
ax.set_xlabel("x")
ax.set_ylabel("y")
ax.set_title(f"1-D toy, seed 0: {len(experts)} experts (thin lines, x = inducing points)")
ax.legend(loc="upper left", fontsize=8)
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}")
