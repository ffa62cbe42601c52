#!/usr/bin/env python3
"""Analysis of inputs/colon_tablet.in runs (thesis chapter 5, section 5.3.4).

Reads, per run directory, colon_tablet_cdr.txt (fix ave/time: time, CDR, phi, solid and
dissolved tablet particles, SST) and colon_tablet_sec.txt (fix ave/chunk: drug dissolved
in each sixth of the tube) and prints a markdown table:
  * cumulative drug release CDR(t) = 1 - sum c / sum c0 (eq. 5.17),
  * disintegration degree phi(t) = 1 - N(C > C_B) / N0 (eq. 5.21) and the time to
    complete disintegration (phi = 100 %), beside Table 5.6,
  * mean shear stress on the tablet SST (eq. 5.18, from compute stress/atom) and the
    shear rate SST / eta, beside the thesis' ranges (L1322),
  * the difference / similarity factors f1, f2 (eqs. 5.19, 5.20) between the release
    profiles (in %) of every pair of runs, on their common time points,
  * zeta = c_s / sum c_s per sixth of the tube at the last output (eq. 5.22).

Usage:
  python tools/thesis/colon_tablet_analysis.py [--out FILE.md] [--png FILE.png]
         NAME=DIR[:VISC] ...        (VISC = low|medium|high, default low)
"""
import math
import os
import sys

ETA = {"low": 1.0e-3, "medium": 13.0e-3, "high": 98.0e-3}
# Table 5.6: disintegration degree at 60 min (%) or time to full disintegration (min)
TABLE_5_6 = {
    "static": ("15%", "0%", "0%"),
    "baseline": ("16%", "0%", "0%"),
    "peg": ("54.3 min", "45.6 min", "16%"),
    "maltose": ("58.4 min", "46.1 min", "13%"),
    "comparison": ("81%", "47%", "33%"),
    "cppw": ("93%", "53.7 min", "57.8 min"),
}
SHEAR_RATE = {"low": "100-2170", "medium": "18-70", "high": "5.5-18"}  # s^-1, L1322
VISC_INDEX = {"low": 0, "medium": 1, "high": 2}


def read_table(path):
    """Rows of numbers of a fix ave/time file (comment lines skipped)."""
    rows = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        rows.append([float(x) for x in line.split()])
    return rows


def read_chunks(path):
    """Last block of a fix ave/chunk file: [(chunk, coord, count, value)]."""
    blocks, cur, left = [], None, 0
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        t = line.split()
        if left == 0:
            left = int(t[1])
            cur = []
            blocks.append((int(t[0]), cur))
        else:
            cur.append([float(x) for x in t])
            left -= 1
    return blocks[-1] if blocks else (0, [])


def f1f2(r, t):
    """Moore and Flanner's factors (eqs. 5.19, 5.20) of two release profiles in %."""
    n = len(r)
    s = sum(r)
    f1 = 100.0 * sum(abs(a - b) for a, b in zip(r, t)) / s if s > 0 else float("nan")
    msd = sum((a - b) ** 2 for a, b in zip(r, t)) / n
    f2 = 50.0 * math.log10(100.0 / math.sqrt(1.0 + msd))
    return f1, f2


def main(argv):
    out, png, runs = None, None, []
    i = 0
    while i < len(argv):
        if argv[i] == "--out":
            out = argv[i + 1]; i += 2; continue
        if argv[i] == "--png":
            png = argv[i + 1]; i += 2; continue
        name, spec = argv[i].split("=", 1)
        d, _, visc = spec.partition(":")
        runs.append((name, d, visc or "low"))
        i += 1
    if not runs:
        sys.exit(__doc__)
    data = {}
    lines = []
    lines.append("| run | simulated | CDR | phi | solid / dissolved | SST mean (max) [Pa] | shear rate mean (max) [1/s] | thesis shear rate [1/s] | Table 5.6 (60 min) |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for name, d, visc in runs:
        rows = read_table(os.path.join(d, "colon_tablet_cdr.txt"))
        # columns: step, time, CDR, phi, nsol, ndis, SST
        t = [r[1] for r in rows]
        cdr = [r[2] for r in rows]
        phi = [r[3] for r in rows]
        sst = [r[6] for r in rows]
        data[name] = (t, cdr, phi, sst, visc)
        full = next((ti for ti, p in zip(t, phi) if p >= 1.0), None)
        pattern = name.split("_")[0]
        tab = TABLE_5_6.get(pattern, ("-", "-", "-"))[VISC_INDEX[visc]]
        eta = ETA[visc]
        sm = sum(sst[1:]) / max(len(sst) - 1, 1)
        sx = max(sst) if sst else 0.0
        last = rows[-1]
        lines.append(
            f"| {name} ({visc}) | {t[-1]:.1f} s | {100 * cdr[-1]:.3f} % | {100 * phi[-1]:.2f} %"
            f"{' (complete at %.1f s)' % full if full is not None else ''} | {int(last[4])} / {int(last[5])} |"
            f" {sm:.3g} ({sx:.3g}) | {sm / eta:.3g} ({sx / eta:.3g}) | {SHEAR_RATE[visc]} | {tab} |"
        )
    names = [r[0] for r in runs]
    if len(names) > 1:
        lines.append("")
        lines.append("| profiles (R - T) | time points | f1 [%] | f2 [%] |")
        lines.append("|---|---|---|---|")
        for a in range(len(names)):
            for b in range(a + 1, len(names)):
                ta, ra = data[names[a]][0], data[names[a]][1]
                tb, rb = data[names[b]][0], data[names[b]][1]
                common = sorted(set(ta) & set(tb))
                common = [x for x in common if x > 0]
                ma = {x: 100 * y for x, y in zip(ta, ra)}
                mb = {x: 100 * y for x, y in zip(tb, rb)}
                if not common:
                    continue
                f1, f2 = f1f2([ma[x] for x in common], [mb[x] for x in common])
                lines.append(f"| {names[a]} - {names[b]} | {len(common)} (to {common[-1]:.1f} s) | {f1:.2f} | {f2:.2f} |")
    lines.append("")
    lines.append("| run | zeta per sixth of the tube (last output; sixth 1 holds the tablet) |")
    lines.append("|---|---|")
    for name, d, visc in runs:
        step, rows = read_chunks(os.path.join(d, "colon_tablet_sec.txt"))
        vals = [r[3] for r in rows]
        s = sum(vals)
        z = " / ".join(f"{v / s:.3f}" for v in vals) if s > 0 else "-"
        lines.append(f"| {name} (step {step}) | {z} |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if out:
        with open(out, "w") as f:
            f.write(text)
    if png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
        for name in names:
            t, cdr, phi, sst, visc = data[name]
            ax[0].plot(t, [100 * c for c in cdr], label=name)
            ax[1].plot(t, sst, label=name)
        ax[0].set_xlabel("t [s]"); ax[0].set_ylabel("CDR [%]")
        ax[1].set_xlabel("t [s]"); ax[1].set_ylabel("SST [Pa]")
        ax[0].legend(); fig.tight_layout(); fig.savefig(png, dpi=80)


if __name__ == "__main__":
    main(sys.argv[1:])
