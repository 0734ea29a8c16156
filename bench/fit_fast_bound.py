#!/usr/bin/env python3
"""fit_fast_bound.py DUMP... — evaluate error estimates of the fast rule offline.

The dumps come from `bench_fast_verify ... DUMP_FILE` (fracture.c, dump_calibration):
one line per spring within 3 eps of a checked decision's threshold, with its true
force error |f_exact - f| / eps, the residual term of the last global solve, and per
tile distance the max and the sum of the tile residuals (all / eps) of the state the
decision was taken in. For each estimate E = bg + A max_d r_d (1 + d/lam)^-p (the
form fracture.c uses, with its depth factor min(cap, 1 + gain Z/4)) over a grid of
(A, lam, p, gain, cap), it prints the largest
err / E (must stay below 1, with margin), how many springs exceed 1 and 0.8, and the
mean E / eps (what the rule pays: a larger estimate needs more windows).
Lines tagged D (an earlier scratch build) are indexed by the node gap d itself."""
import sys


def load(paths):
    rows = []
    for fn in paths:
        for line in open(fn):
            t = line.split()
            if not t or t[0] not in ("C", "D"):
                continue
            err, bg = float(t[4]), float(t[6])
            v = list(map(float, t[8:]))
            if t[0] == "C":
                ds, mx = v[0::3], v[1::3]
            else:
                mx = v[0::2]
                ds = list(range(len(mx)))  # indexed by the node gap itself
            rows.append((err, bg, list(zip(ds, mx)), int(t[2])))
    return rows


def estimate(row, A, lam, p, gain=0.0, cap=1.0):
    """bg + A min(cap, 1 + gain Z/4) max_d r_d (1 + d/lam)^-p: Z is the spring's plane (its
    tile layer Z/4 sets the depth factor; fracture.c tile_a)."""
    _, bg, terms, Z = row
    return bg + A * min(cap, 1.0 + gain * (Z // 4)) * max((m * (1 + d / lam) ** -p for d, m in terms), default=0.0)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    rows = load(sys.argv[1:])
    print(f"{len(rows)} springs near the threshold")
    print("A\tlam\tp\tgain\tcap\tmax_err/E\tn>1\tn>0.8\tmean_E/eps")
    grid = [(2.5, 3, 1, 0, 1), (3, 3, 1, 0, 1), (4, 3, 1, 0, 1), (5, 3, 1, 0, 1), (2.5, 16, 1, 0, 1),
            (3, 16, 1, 0, 1), (3, 2, 0.5, 0, 1), (4, 2, 0.5, 0, 1), (3, 3, 0.4, 0, 1), (3.5, 3, 0.4, 0, 1),
            (4, 6, 0.5, 0, 1), (3, 3, 0.4, 0.25, 2), (3, 3, 0.4, 0.2, 2), (3, 3, 0.4, 0.35, 2), (3.3, 3, 0.4, 0.25, 2)]
    for A, lam, p, g, cap in grid:
        ratios = [r[0] / estimate(r, A, lam, p, g, cap) for r in rows]
        mean_e = sum(estimate(r, A, lam, p, g, cap) for r in rows) / len(rows)
        print(f"{A}\t{lam}\t{p}\t{g}\t{cap}\t{max(ratios):.3f}\t{sum(x > 1 for x in ratios)}\t"
              f"{sum(x > 0.8 for x in ratios)}\t{mean_e:.3f}")


if __name__ == "__main__":
    main()
