#!/usr/bin/env python3
"""Would a cluster-pair neighbour list (GROMACS's nbnxm layout) pay for SPH?

A cluster-pair kernel loads the j particles of a cluster as plain vectors (no
gathers, no transposes) and computes every i-j pair of an i-cluster and a
j-cluster whose bounding boxes lie within the cutoff, masking the pairs beyond
it.  It pays when the lanes it computes are mostly inside the cutoff.  This
script measures that share ("lane efficiency") on the particles of
tools/bench/sph_bench.in (a cubic lattice, spacing 1, Gaussian displacements of
`--disorder` spacings), for cutoffs in lattice spacings: the thesis decks' h is
2.1-4 spacings, the benchmark's 2.0.

Clusters are built as GROMACS builds them: columns of `--col` x `--col`
spacings in x-y, particles sorted by z within a column, cut into runs of
`--size`.  A cluster pair is listed when the distance between the two bounding
boxes is below the cutoff (no buffer: the most favourable case).  Efficiency =
pairs inside the cutoff / lanes computed (size^2 per listed pair; an i-cluster
with itself counts its size^2 lanes and its size(size-1) ordered pairs).  Only
i-clusters at least one cutoff from the sample's faces are counted, so the
sample needs no periodic images.

    .venv/bin/python tools/bench/cluster_efficiency.py [--n 24] [--disorder 0.05]

prints a markdown table (tools/results/speed/CLUSTER.md holds one run).
"""

import argparse

import numpy as np


def clusters(x, size, col):
    """Cluster members (index arrays into x) in GROMACS's column order."""
    # column faces half a spacing off the lattice planes (a face through a plane
    # would split its sites between two columns at random)
    cx = np.floor((x[:, 0] + 0.5) / col).astype(np.int64)
    cy = np.floor((x[:, 1] + 0.5) / col).astype(np.int64)
    key = cx * 100003 + cy
    order = np.lexsort((x[:, 2], key))
    ks = key[order]
    out = []
    start = 0
    n = len(order)
    while start < n:
        end = start
        while end < n and ks[end] == ks[start]:
            end += 1
        for s in range(start, end, size):
            out.append(order[s:min(s + size, end)])
        start = end
    return out


def efficiency(x, rc, size, col, extent):
    """(lanes computed, pairs inside rc, i-clusters counted) for one layout."""
    cl = clusters(x, size, col)
    lo = np.array([x[c].min(axis=0) for c in cl])
    hi = np.array([x[c].max(axis=0) for c in cl])
    rc2 = rc * rc
    lanes = useful = counted = 0
    for k, c in enumerate(cl):
        if (lo[k] < rc + 0.5).any() or (hi[k] > extent - rc - 1.5).any():
            continue
        counted += 1
        gap = np.maximum(0.0, np.maximum(lo - hi[k], lo[k] - hi))
        near = np.nonzero((gap * gap).sum(axis=1) < rc2)[0]
        a = x[c]
        for m in near:
            b = x[cl[m]]
            r2 = ((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)
            inside = int((r2 < rc2).sum())
            if m == k:
                inside -= len(c)
            lanes += size * size
            useful += inside
    return lanes, useful, counted


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=24, help="lattice sites per edge (a multiple of 8: full clusters)")
    ap.add_argument("--disorder", type=float, default=0.05)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rc", default="2.0,2.5,3.0,4.0", help="cutoffs in spacings")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    g = np.arange(args.n, dtype=float)
    x = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    x += rng.normal(0.0, args.disorder, x.shape)
    layouts = [(4, 2.0), (4, 1.0), (8, 2.0), (2, 1.0)]
    print(f"lattice {args.n}^3, disorder {args.disorder} spacings, seed {args.seed}")
    print()
    print("| cutoff (spacings) | cluster | column | lane efficiency | "
          "pairs/atom inside (full) |")
    print("|---|---|---|---|---|")
    for rc in (float(r) for r in args.rc.split(",")):
        for size, col in layouts:
            lanes, useful, counted = efficiency(x, rc, size, col, float(args.n))
            eff = useful / lanes if lanes else float("nan")
            per = useful / (counted * size) if counted else float("nan")
            print(f"| {rc:g} | {size} | {col:g}x{col:g} | {eff:.2f} | {per:.0f} |")


if __name__ == "__main__":
    main()
