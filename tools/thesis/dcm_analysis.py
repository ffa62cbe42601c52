#!/usr/bin/env python3
"""Thesis measures of the Dynamic Colon Model digital twin (inputs/dcm.in, chapter 6).

Reads the fix ave/time files a full run of inputs/dcm.in writes (dcm_vel.txt: mean
axial velocity over the cross-section at segments 2, 6, 10; dcm_wall.txt: occlusion
of segments 1-10; dcm_shear.txt: mean bottom-wall shear rate at segments 2, 6, 10, from
compute stress/atom, see the deck's header) and prints, beside the thesis' numbers
(section 6.4, L1469, L1841 of the thesis text):

  - per segment, during its local wall activity (from the upstream segment's
    contraction, through the segment's relaxation and contraction, to the end of its
    slow relaxation back): the largest antegrade (positive) and backflow (negative)
    mean axial velocity, cm/s;
  - the peak mean wall shear rate, 1/s (during the local activity and over the run);
  - the wall motion reached (least and largest occlusion, %).

A run cut short (a part of the 60 s) is analysed as far as it goes; segments whose
activity window the run has not reached are marked so.

Usage: dcm_analysis.py [--dir DIR] [--wave slow|fast] [--label TEXT] [--out FILE.md]
                       [--png FILE.png] [--dt 5e-4] [--t0 0]
(numpy; matplotlib only for --png; /work/main/.venv/bin/python has both)
"""
import argparse
import os
import sys

import numpy as np

THESIS = {
    "antegrade": (0.06, 0.78),      # cm/s, all conditions (L1469)
    "backflow": (-2.16, -0.21),     # cm/s, all conditions (L1469)
    "shear_range": (5.11, 20.34),   # 1/s, peak mean wall shear rate, twin (L1469)
    "shear_seg6": 19.48,            # 1/s, segment 6, slow wave, LOVIS, 80 % (L1841)
    "shear_seg2": 10.60,            # 1/s, segment 2, same conditions (L1841)
}


def read_ave_time(path):
    """Rows of a fix ave/time file (scalar mode): array (nrows, 1 + nvalues)."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            rows.append([float(t) for t in line.split()])
    if not rows:
        sys.exit(f"dcm_analysis.py: {path} holds no data")
    return np.array(rows)


def window(seg, period, t0):
    """Local activity of segment seg (1-based): from the contraction of the segment
    upstream (u = 0.4 of segment seg-1: the thesis' antegrade flow comes from "initial
    relaxation of the walls and contraction of the immediately upstream segment", L1764)
    to the end of the segment's own relaxation back (u = 2), with
    u = (t - t0 - (seg-1) D) / D, D = period / 10."""
    d = period / 10.0
    start = t0 + (seg - 1) * d
    return start - 0.6 * d, start + 2.0 * d


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", default=".")
    ap.add_argument("--wave", default="slow", choices=("slow", "fast"))
    ap.add_argument("--label", default="slow wave, LOVIS, 80 %")
    ap.add_argument("--dt", type=float, default=5.0e-4)
    ap.add_argument("--t0", type=float, default=0.0)
    ap.add_argument("--out")
    ap.add_argument("--png")
    a = ap.parse_args()
    period = 60.0 if a.wave == "slow" else 35.0

    vel = read_ave_time(os.path.join(a.dir, "dcm_vel.txt"))
    wall = read_ave_time(os.path.join(a.dir, "dcm_wall.txt"))
    shear = read_ave_time(os.path.join(a.dir, "dcm_shear.txt"))
    tv, ts, tw = vel[:, 0] * a.dt, shear[:, 0] * a.dt, wall[:, 0] * a.dt
    tmax = min(tv[-1], ts[-1], tw[-1])

    lines = []
    out = lines.append
    out(f"### DCM digital twin, {a.label}: thesis measures")
    out("")
    out(f"Run analysed: 0 - {tmax:.2f} s simulated ({len(tv)} samples every {tv[1] - tv[0]:.2f} s; "
        f"the thesis' run: {period:.0f} s).")
    out("")
    out("| segment | activity window (s) | antegrade max (cm/s) | backflow min (cm/s) "
        "| peak mean wall shear rate in window (1/s) | occlusion reached (%) |")
    out("|---|---|---|---|---|---|")
    ante, back, peaks = [], [], {}
    for col, seg in enumerate((2, 6, 10), start=1):
        lo, hi = window(seg, period, a.t0)
        if lo >= tmax:
            out(f"| {seg} | {lo:.1f} - {hi:.1f} | not reached | not reached | not reached | not reached |")
            continue
        part = "" if hi <= tmax else f" (run ends at {tmax:.1f})"
        mv = (tv >= lo) & (tv <= hi)
        ms = (ts >= lo) & (ts <= hi)
        mw = (tw >= lo) & (tw <= hi)
        v = vel[mv, col] * 100.0
        vmax, vmin = float(v.max()), float(v.min())
        g = shear[ms, col]
        gmax = float(g.max())
        occ = wall[mw, seg]
        ante.append(vmax)
        back.append(vmin)
        peaks[seg] = gmax
        out(f"| {seg} | {lo:.1f} - {hi:.1f}{part} | {vmax:.3f} | {vmin:.3f} | {gmax:.2f} "
            f"| {occ.min():.1f} / {occ.max():.1f} |")
    out("")
    run_peak = {seg: float(shear[:, c].max()) for c, seg in enumerate((2, 6, 10), start=1)}
    out("| measure | twin (this run) | thesis |")
    out("|---|---|---|")
    if ante:
        out(f"| antegrade mean axial velocity during local activity, cm/s | "
            f"{min(ante):.3f} - {max(ante):.3f} | {THESIS['antegrade'][0]} - {THESIS['antegrade'][1]} "
            "(all 8 conditions) |")
        out(f"| backflow mean axial velocity during local activity, cm/s | "
            f"{min(back):.3f} - {max(back):.3f} | {THESIS['backflow'][0]} - {THESIS['backflow'][1]} "
            "(all 8 conditions) |")
    for seg, ref in ((2, THESIS["shear_seg2"]), (6, THESIS["shear_seg6"])):
        got = f"{peaks[seg]:.2f}" if seg in peaks else "not reached"
        out(f"| peak mean wall shear rate, segment {seg}, 1/s (window; whole run {run_peak[seg]:.2f}) "
            f"| {got} | {ref} (slow, LOVIS, 80 %) |")
    if peaks:
        out(f"| peak mean wall shear rate, segments reached, 1/s | {min(peaks.values()):.2f} - "
            f"{max(peaks.values()):.2f} | {THESIS['shear_range'][0]} - {THESIS['shear_range'][1]} "
            "(all conditions) |")
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)

    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(3, 3, figsize=(12, 7), sharex="col")
        for c, seg in enumerate((2, 6, 10)):
            ax[0, c].plot(tw, wall[:, seg], "k-")
            ax[0, c].set_title(f"segment {seg}")
            ax[1, c].plot(tv, vel[:, c + 1] * 100.0, "b-")
            ax[2, c].plot(ts, shear[:, c + 1], "r-")
            lo, hi = window(seg, period, a.t0)
            if lo < tmax:
                for r in range(3):
                    ax[r, c].axvspan(lo, min(hi, tmax), color="0.9")
            ax[2, c].set_xlabel("t (s)")
        ax[0, 0].set_ylabel("occlusion (%)")
        ax[1, 0].set_ylabel("mean vx (cm/s)")
        ax[2, 0].set_ylabel("wall shear rate (1/s)")
        fig.suptitle(f"DCM digital twin (rlmp), {a.label}")
        fig.tight_layout()
        fig.savefig(a.png, dpi=80)


if __name__ == "__main__":
    main()
