#!/usr/bin/python3
"""Streams of the differential check (scripts/diffcheck.sh, docs/results/diffcheck.md).

diffcheck_streams.py OUT [--seeds N] [--seeds-2d N] [--sarcos DIR] [--arm-data EXE]

Writes OUT/<stream>_train.csv, OUT/<stream>_test.csv (no header, inputs then target), one
inducing file per stream family (OUT/<family>_Z.csv, for the frozen configurations) and
OUT/manifest.json (one entry per stream: files, D, M, lambda, batch, init, the frozen
hyperparameters in data units, its family). Every file is in the working units both tools
use without --standardize: SARCOS and the arm are standardised here, inputs and target by the
mean and population std of the training rows used, so the two tools' different --standardize
conventions (docs/results/diffcheck.md) do not enter the comparison.

Families (seeds = numpy default_rng(seed)):
  sinc   the paper's 1-D toy (docs/results/toy.md): 500 samples uniform on [-4,-0.5) U [0,4],
         sorted, y = sinc(x) + N(0, 0.2^2); x divided by its std; test: 1000 points of [-5,5],
         noise-free.  M 10, lambda 0.5, batches of 20, init 20.
  ns1d   non-stationary 1-D: 500 samples uniform on [-3,3], sorted, y = sin(4x) for x < 0 and
         0.6 sin(0.7x) + 0.2x after, noise N(0, 0.2^2); test: 500 grid points on the training
         range, noise-free.  M 10, lambda 0.5, batches of 20, init 20.
  s2d    2-D: 600 samples along a Lissajous path (2 sin(0.9t + phi), 1.5 sin(1.3t)), t in
         [0, 20] plus N(0, 0.05^2) per coordinate, y = sin(1.5 x1) cos(x2) + 0.3 x2 + N(0, 0.1^2);
         test: 400 points of the same path at random t, noise-free.  M 20, lambda 1, batches
         of 20, init 40.
  sarcos the first 1,000 / 3,000 real-SARCOS training rows (torque 1), test: the first 1,000
         odd test rows (not in the training file).  M 50, lambda 3.5, batches of 50, init 100.
  arm    ogpoe-arm-data --train-rows 1000 --test-rows 1000 --seed 1 (torque 1).  Same settings.
"""
import argparse
import gzip
import json
import os
import subprocess
import sys

import numpy as np


def write(path, A):
    np.savetxt(path, A, delimiter=",", fmt="%.17g")


def sinc_stream(seed):
    rng = np.random.default_rng(seed)
    n = 500
    # uniform on [-4,-0.5) U [0,4]: lengths 3.5 and 4
    u = rng.uniform(0.0, 7.5, n)
    x = np.where(u < 3.5, -4.0 + u, u - 3.5)
    x.sort()
    y = np.sinc(x) + 0.2 * rng.standard_normal(n)
    s = x.std()
    xt = np.linspace(-5.0, 5.0, 1000)
    return np.c_[x / s, y], np.c_[xt / s, np.sinc(xt)]


def ns1d_f(x):
    return np.where(x < 0.0, np.sin(4.0 * x), 0.6 * np.sin(0.7 * x) + 0.2 * x)


def ns1d_stream(seed):
    rng = np.random.default_rng(seed)
    x = np.sort(rng.uniform(-3.0, 3.0, 500))
    y = ns1d_f(x) + 0.2 * rng.standard_normal(500)
    xt = np.linspace(x.min(), x.max(), 500)
    return np.c_[x, y], np.c_[xt, ns1d_f(xt)]


def s2d_path(t, phi):
    return np.c_[2.0 * np.sin(0.9 * t + phi), 1.5 * np.sin(1.3 * t)]


def s2d_f(X):
    return np.sin(1.5 * X[:, 0]) * np.cos(X[:, 1]) + 0.3 * X[:, 1]


def s2d_stream(seed):
    rng = np.random.default_rng(seed)
    phi = rng.uniform(0, 2 * np.pi)
    t = np.linspace(0.0, 20.0, 600)
    X = s2d_path(t, phi) + 0.05 * rng.standard_normal((600, 2))
    y = s2d_f(X) + 0.1 * rng.standard_normal(600)
    tt = rng.uniform(0.0, 20.0, 400)
    Xt = s2d_path(tt, phi) + 0.05 * rng.standard_normal((400, 2))
    return np.c_[X, y], np.c_[Xt, s2d_f(Xt)]


def standardise(train, test):
    m = train.mean(axis=0)
    s = train.std(axis=0)
    s[s <= 0] = 1.0
    return (train - m) / s, (test - m) / s


def read_gz(path):
    with gzip.open(path, "rt") as f:
        return np.loadtxt(f, delimiter=",")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("out")
    p.add_argument("--seeds", type=int, default=24)
    p.add_argument("--seeds-2d", type=int, default=20)
    p.add_argument("--sarcos", default="")
    p.add_argument("--arm-data", default="")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    man = []

    def add(name, family, train, test, D, M, lam, batch, init, hyper, seed):
        tr = os.path.join(a.out, name + "_train.csv")
        te = os.path.join(a.out, name + "_test.csv")
        write(tr, train)
        write(te, test)
        man.append(dict(name=name, family=family, train=tr, test=te, dim=D, M=M, lam=lam,
                        batch=batch, init=init, hyper=hyper, seed=seed,
                        inducing=os.path.join(a.out, family + "_Z.csv")))

    # frozen-configuration inducing inputs: spread over the family's input range
    write(os.path.join(a.out, "sinc_Z.csv"), np.linspace(-4.0, 4.0, 10)[:, None] / 2.3)
    write(os.path.join(a.out, "ns1d_Z.csv"), np.linspace(-3.0, 3.0, 10)[:, None])
    g1, g2 = np.meshgrid(np.linspace(-2.0, 2.0, 5), np.linspace(-1.5, 1.5, 4))
    write(os.path.join(a.out, "s2d_Z.csv"), np.c_[g1.ravel(), g2.ravel()])
    for s in range(a.seeds):
        tr, te = sinc_stream(s)
        add(f"sinc_s{s}", "sinc", tr, te, 1, 10, 0.5, 20, 20, [0.3, 0.4, 0.04], s)
    for s in range(a.seeds):
        tr, te = ns1d_stream(s)
        add(f"ns1d_s{s}", "ns1d", tr, te, 1, 10, 0.5, 20, 20, [0.5, 0.5, 0.04], s)
    for s in range(a.seeds_2d):
        tr, te = s2d_stream(s)
        add(f"s2d_s{s}", "s2d", tr, te, 2, 20, 1.0, 20, 40, [0.5, 0.8, 0.8, 0.01], s)
    h21 = [1.0] + [3.0] * 21 + [0.01]
    if a.sarcos:
        trf = os.path.join(a.sarcos, "sarcos_real_train.csv.gz")
        tef = os.path.join(a.sarcos, "sarcos_real_test.csv.gz")
        if os.path.exists(trf) and os.path.exists(tef):
            TR = read_gz(trf)[:, :22]
            TE = read_gz(tef)[1::2, :22][:1000]
            for n in (1000, 3000):
                tr, te = standardise(TR[:n], TE)
                name = f"sarcos{n}"
                write(os.path.join(a.out, name + "_Z.csv"), tr[np.linspace(0, n - 1, 50).astype(int), :21])
                add(name, name, tr, te, 21, 50, 3.5, 50, 100, h21, 0)
            # the raw first 1,000 rows too: the --standardize conventions side by side
            write(os.path.join(a.out, "sarcos1000raw_train.csv"), TR[:1000])
            write(os.path.join(a.out, "sarcos1000raw_test.csv"), TE)
        else:
            sys.stderr.write(f"diffcheck_streams: no SARCOS files in {a.sarcos}\n")
    if a.arm_data:
        d = os.path.join(a.out, "armraw")
        subprocess.run([a.arm_data, "--out", d, "--name", "arm", "--train-rows", "1000",
                        "--test-rows", "1000", "--seed", "1"], check=True,
                       stdout=subprocess.DEVNULL)
        TR = read_gz(os.path.join(d, "arm_train.csv.gz"))[:, :22]
        TE = read_gz(os.path.join(d, "arm_test.csv.gz"))[:, :22]
        tr, te = standardise(TR, TE)
        write(os.path.join(a.out, "arm_Z.csv"), tr[np.linspace(0, 999, 50).astype(int), :21])
        add("arm", "arm", tr, te, 21, 50, 3.5, 50, 100, h21, 0)
    with open(os.path.join(a.out, "manifest.json"), "w") as f:
        json.dump(man, f, indent=1)
    print(f"diffcheck_streams: {len(man)} streams in {a.out}")


if __name__ == "__main__":
    main()
