#!/usr/bin/python3
"""Writes the low-dimensional streams of docs/results/robots.md ("The default configuration")
into DIR (plain Python, no NumPy): the 1-D toy (sinc, noise sd 0.2, 500 and 2,000 samples sorted
in x and the same shuffled, seeds 0-3; test: 1,000 noise-free points of [-5, 5]), ns1d and s2d as
in scripts/diffcheck_streams.py (seeds 100-105), and s3d, a 3-D excitation-like path of 3,000
samples. Usage: lowd_streams.py DIR"""
import math
import os
import random
import sys


def write(path, rows):
    with open(path, "w") as f:
        for r in rows:
            f.write(",".join(repr(v) for v in r) + "\n")


def sinc(x):
    return 1.0 if abs(x) < 1e-12 else math.sin(math.pi * x) / (math.pi * x)


def ns1d_f(x):
    return math.sin(4 * x) if x < 0 else 0.6 * math.sin(0.7 * x) + 0.2 * x


def s2d_f(a, b):
    return math.sin(1.5 * a) * math.cos(b) + 0.3 * b


def s3d_f(a, b, c):
    return math.sin(a) * math.cos(0.7 * b) + 0.5 * math.sin(1.3 * c) * a + 0.2 * b * c


def main(out):
    os.makedirs(out, exist_ok=True)
    for seed in range(4):
        r = random.Random(seed)
        for n, name in ((500, "s"), (2000, "l")):
            xs = sorted((lambda t: -4 + t if t < 3.5 else t - 3.5)(r.uniform(0, 7.5))
                        for _ in range(n))
            write(os.path.join(out, f"train_{name}{seed}.csv"),
                  [(x, sinc(x) + r.gauss(0, 0.2)) for x in xs])
            rows = [(x, sinc(x) + r.gauss(0, 0.2)) for x in xs]
            r.shuffle(rows)
            write(os.path.join(out, f"train_{name}{seed}_shuf.csv"), rows)
    write(os.path.join(out, "test.csv"),
          [(-5 + 10 * i / 999, sinc(-5 + 10 * i / 999)) for i in range(1000)])
    for s in range(6):
        r = random.Random(100 + s)
        xs = sorted(r.uniform(-3, 3) for _ in range(500))
        write(os.path.join(out, f"ns1d_{s}_train.csv"),
              [(x, ns1d_f(x) + 0.2 * r.gauss(0, 1)) for x in xs])
        grid = [xs[0] + (xs[-1] - xs[0]) * i / 499 for i in range(500)]
        write(os.path.join(out, f"ns1d_{s}_test.csv"), [(x, ns1d_f(x)) for x in grid])
        phi = r.uniform(0, 2 * math.pi)

        def path(t):
            return 2 * math.sin(0.9 * t + phi), 1.5 * math.sin(1.3 * t)

        tr = []
        for i in range(600):
            a, b = path(20 * i / 599)
            a += 0.05 * r.gauss(0, 1)
            b += 0.05 * r.gauss(0, 1)
            tr.append((a, b, s2d_f(a, b) + 0.1 * r.gauss(0, 1)))
        te = []
        for i in range(400):
            a, b = path(r.uniform(0, 20))
            a += 0.05 * r.gauss(0, 1)
            b += 0.05 * r.gauss(0, 1)
            te.append((a, b, s2d_f(a, b)))
        write(os.path.join(out, f"s2d_{s}_train.csv"), tr)
        write(os.path.join(out, f"s2d_{s}_test.csv"), te)
        ph = [r.uniform(0, 6.28) for _ in range(3)]

        def p3(t):
            return (2 * math.sin(0.31 * t + ph[0]), 1.8 * math.sin(0.47 * t + ph[1]),
                    1.5 * math.sin(0.73 * t + ph[2]))

        tr = []
        for i in range(3000):
            a, b, c = p3(i * 0.05)
            tr.append((a, b, c, s3d_f(a, b, c) + 0.1 * r.gauss(0, 1)))
        te = []
        for i in range(1000):
            a, b, c = p3(r.uniform(0, 150))
            a += 0.1 * r.gauss(0, 1)
            te.append((a, b, c, s3d_f(a, b, c)))
        write(os.path.join(out, f"s3d_{s}_train.csv"), tr)
        write(os.path.join(out, f"s3d_{s}_test.csv"), te)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
