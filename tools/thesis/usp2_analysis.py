#!/usr/bin/env python3
"""Released-mass analysis of the mini-USP II decks (thesis chapter 7, inputs/mini_usp2.in).

The thesis (L2189-2199, Table 7.8) reports that the API mass flow from the tablet
follows phi* = eps D^alpha with alpha = 0.61 for every bond-breaking threshold X
(eps = 2.3e-3, 2.9e-3, 2.4e-3, 1.9e-3 for X = 0.1, 0.35, 0.60, 0.85; phi* in kg/s,
D in m^2/s), and that X = 0.35 matches the experimental tablet (8.29e-9 kg/s at
D = 8e-10, Pe = 9.15e5).

Input: run directories, each holding the deck's release file (mini_usp2_release.txt,
columns: step, time, released mass (fluid side), released fraction, tablet
particles left, bonded tablet particles, mass the tablet lost) and named
`..._X<X>_D<D>` (e.g. run_X0.35_D8e-6), or given as X:D:path.
For each run the mass flow phi is the least-squares slope of the tablet's lost
mass over time over the window of the file (after the deck's spin-up), skipping
the first `--skip` fraction of it (the start-up of the diffusive boundary
layer). Per X, alpha and eps come from a straight-line fit of log phi against
log D; eps is also given at the thesis' alpha = 0.61.

Usage: usp2_analysis.py [--skip 0.2] [--out FILE.md] DIR|X:D:PATH ...
Prints a markdown table (and writes it to --out).
"""
import argparse
import math
import os
import re

THESIS_ALPHA = 0.61
THESIS_EPS = {0.1: 2.3e-3, 0.35: 2.9e-3, 0.6: 2.4e-3, 0.85: 1.9e-3}
EXPERIMENT_PHI = 8.29e-9  # kg/s at D = 8e-10 (L2199)


def read_release(path):
    """Rows of the fix ave/time file as lists of floats."""
    rows = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        rows.append([float(v) for v in line.split()])
    return rows


def slope(ts, ys):
    """Least-squares slope of ys against ts."""
    n = len(ts)
    mt, my = sum(ts) / n, sum(ys) / n
    sxx = sum((t - mt) ** 2 for t in ts)
    sxy = sum((t - mt) * (y - my) for t, y in zip(ts, ys))
    return sxy / sxx


def fit_line(xs, ys):
    """Straight line y = a + b x: (a, b)."""
    b = slope(xs, ys)
    a = sum(ys) / len(ys) - b * sum(xs) / len(xs)
    return a, b


def parse_run(arg):
    """(X, D, release file path) from X:D:PATH or a directory named ..._X<X>_D<D>."""
    if ":" in arg:
        x, d, path = arg.split(":", 2)
        return float(x), float(d), path
    m = re.search(r"X([0-9.eE+-]+)_D([0-9.eE+-]+)/?$", arg.rstrip("/"))
    if not m:
        raise SystemExit(f"{arg}: name it ..._X<X>_D<D> or give X:D:PATH")
    return float(m.group(1)), float(m.group(2)), os.path.join(arg, "mini_usp2_release.txt")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--skip", type=float, default=0.2,
                    help="fraction of each window skipped at its start (default 0.2)")
    ap.add_argument("--out", help="also write the markdown to this file")
    ap.add_argument("--note", default="", help="a line printed under the table")
    ap.add_argument("--bins", type=int, default=0,
                    help="also give phi in this many equal parts of the window, and the "
                         "exponent between neighbouring D per part (how alpha evolves)")
    args = ap.parse_args()

    runs = {}
    for arg in args.runs:
        x, d, path = parse_run(arg)
        rows = read_release(path)
        if len(rows) < 4:
            raise SystemExit(f"{path}: fewer than 4 rows")
        t0, t1 = rows[0][1], rows[-1][1]
        keep = [r for r in rows if r[1] >= t0 + args.skip * (t1 - t0)]
        phi = slope([r[1] for r in keep], [r[6] for r in keep])
        phi_fluid = slope([r[1] for r in keep], [r[2] for r in keep])
        parts = []
        for k in range(args.bins):
            a, b = t0 + k * (t1 - t0) / args.bins, t0 + (k + 1) * (t1 - t0) / args.bins
            sub = [r for r in rows if a <= r[1] <= b]
            parts.append((a - t0, b - t0, slope([r[1] for r in sub], [r[6] for r in sub])))
        runs.setdefault(x, []).append({
            "D": d, "phi": phi, "phi_fluid": phi_fluid, "t": t1 - t0, "parts": parts,
            "lost": rows[-1][6] / (9.73e-7 * 576), "left": rows[-1][4], "bonded": rows[-1][5],
        })

    out = []
    out.append("| X | D [m²/s] | window [s] | φ [kg/s] (tablet side) | φ [kg/s] (fluid side) "
               "| released | weakened | φ/D^0.61 |")
    out.append("|---|---|---|---|---|---|---|---|")
    fits = []
    for x in sorted(runs):
        rs = sorted(runs[x], key=lambda r: -r["D"])
        for r in rs:
            out.append(f"| {x:g} | {r['D']:.1e} | {r['t']:.3g} | {r['phi']:.3e} | "
                       f"{r['phi_fluid']:.3e} | {100 * r['lost']:.3g} % | "
                       f"{576 - r['bonded']:.0f} | {r['phi'] / r['D'] ** THESIS_ALPHA:.3e} |")
        good = [r for r in rs if r["phi"] > 0]
        if len(good) >= 2:
            a, b = fit_line([math.log(r["D"]) for r in good], [math.log(r["phi"]) for r in good])
            eps061 = math.exp(sum(math.log(r["phi"]) - THESIS_ALPHA * math.log(r["D"])
                                  for r in good) / len(good))
            # local exponents between neighbouring D values
            loc = []
            for r1, r2 in zip(good, good[1:]):
                loc.append(math.log(r1["phi"] / r2["phi"]) / math.log(r1["D"] / r2["D"]))
            fits.append((x, b, math.exp(a), eps061, loc))
    out.append("")
    out.append("| X | α (fit) | ε (fit) | ε at α = 0.61 | thesis α | thesis ε | local α between neighbouring D |")
    out.append("|---|---|---|---|---|---|---|")
    for x, b, eps, eps061, loc in fits:
        te = THESIS_EPS.get(round(x, 2))
        out.append(f"| {x:g} | {b:.3f} | {eps:.3e} | {eps061:.3e} | {THESIS_ALPHA} | "
                   f"{te if te is not None else '-'} | {', '.join(f'{v:.2f}' for v in loc)} |")
    for x, b, eps, eps061, loc in fits:
        phi_exp = eps * 8e-10 ** b
        out.append("")
        out.append(f"X = {x:g}: the fit gives φ(D = 8e-10) = {phi_exp:.3e} kg/s "
                   f"(thesis' experimental tablet {EXPERIMENT_PHI:.3g} kg/s).")
    if args.bins:
        for x in sorted(runs):
            rs = sorted(runs[x], key=lambda r: -r["D"])
            out.append("")
            out.append(f"X = {x:g}, φ [kg/s] in {args.bins} parts of the window (time after activation):")
            out.append("")
            head = "| t [s] | " + " | ".join(f"D = {r['D']:.0e}" for r in rs) + " | local α |"
            out.append(head)
            out.append("|" + "---|" * (len(rs) + 2))
            for k in range(args.bins):
                a, b, _ = rs[0]["parts"][k]
                phis = [r["parts"][k][2] for r in rs]
                loc = [math.log(p1 / p2) / math.log(r1["D"] / r2["D"])
                       for p1, p2, r1, r2 in zip(phis, phis[1:], rs, rs[1:]) if p1 > 0 and p2 > 0]
                out.append(f"| {a:.2f}–{b:.2f} | " + " | ".join(f"{p:.3e}" for p in phis)
                           + " | " + ", ".join(f"{v:.3f}" for v in loc) + " |")
    if args.note:
        out.append("")
        out.append(args.note)
    text = "\n".join(out) + "\n"
    print(text, end="")
    if args.out:
        os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
        open(args.out, "w").write(text)


if __name__ == "__main__":
    main()
