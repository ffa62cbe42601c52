#!/usr/bin/env python3
"""Thesis chapter 4 measures from runs of inputs/colon_peristalsis.in.

Usage:
  colon_peristalsis_analysis.py FULL_DIR [PARTIAL_DIR] [--out results.md] [--png fig.png] [--tmax T]

FULL_DIR is the directory a `-var fill full` run wrote its files into, PARTIAL_DIR
(optional) that of a `-var fill partial` run. Reads colon_peristalsis_probe.txt
(fix ave/chunk of the probe pressure per 2.5 cm bin), colon_peristalsis_vel.txt
(max/min/mean axial velocity of the liquid, max probe pressure, min membrane radius),
colon_peristalsis_axial.txt (mean axial velocity per 1 cm bin) and
colon_peristalsis_tracer.dump (tracer positions every 0.5 s), and prints a markdown
table beside the thesis' numbers (chapter 4, thesis lines 800-928):
  * probe: maximum pressure (thesis 1,260 Pa, completely filled), where and when; the
    normalised pressure p* = p/p_max at each sensor the wave has crossed (peak value,
    peak time, and the width of the peak above p* = 0.5), to set beside manometry,
    which the thesis normalises the same way (16,430 Pa);
  * tracers: axial spread (standard deviation of the unwrapped x), the number of 2.5 cm
    sections holding at least 2 % of them, and the coefficient of variation of their
    count over the sections they reach, at 5, 10, 15 s (thesis: uniformly spread after
    15 s in the filled model, still patchy in the 40 % model; 20 % further after 10 s);
  * velocity: peak axial velocity of the liquid over the run (thesis: the filled model's
    about twice the 40 % model's) and the mean |vx| along the colon.
Needs numpy (and matplotlib for --png).
"""
import argparse
import os
import sys

import numpy as np

DT = 5.0e-4  # the deck's time step (s)
TMAX = float("inf")  # --tmax: the filled run's records after it are left out (a blown-up last step)
L = 0.60  # tube length (m)


def read_chunks(path):
    """fix ave/chunk file -> (steps, array [nstep, nchunk, ncol])."""
    steps, blocks, cur = [], [], None
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                continue
            t = line.split()
            if len(t) == 3:
                steps.append(int(t[0]))
                cur = []
                blocks.append(cur)
            elif t:
                cur.append([float(v) for v in t])
    n = min(len(b) for b in blocks) if blocks else 0
    return np.array(steps), np.array([b[:n] for b in blocks if len(b) >= n])


def read_table(path):
    rows = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    return np.array([[float(v) for v in r] for r in rows])


def read_dump(path):
    """text dump -> list of (step, {column: array})."""
    out = []
    lines = open(path).read().split("\n")
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            cols = lines[i + 8].split()[2:]
            data = np.array([[float(v) for v in l.split()] for l in lines[i + 9:i + 9 + n]])
            if len(data) < n:
                break
            out.append((step, {c: data[:, k] for k, c in enumerate(cols)}))
            i += 9 + n
        else:
            i += 1
    return out


def probe_measures(d):
    steps, a = read_chunks(os.path.join(d, "colon_peristalsis_probe.txt"))
    keep = steps * DT <= TMAX + 1e-9
    steps, a = steps[keep], a[keep]
    t = steps * DT
    x = a[0, :, 1]
    p = a[:, :, 3]
    k = np.unravel_index(np.argmax(p), p.shape)
    pmax = p[k]
    ps = p / pmax
    sensors = []
    for j, xc in enumerate(x):
        # the contraction's middle passes x at (x - 0.05)/0.01 + 2.5 s
        tmid = (xc - 0.05) / 0.01 + 2.5
        if tmid > t[-1] or xc < 0.05:
            continue
        jj = np.argmax(ps[:, j])
        above = t[ps[:, j] >= 0.5]
        width = above[-1] - above[0] if len(above) else 0.0
        sensors.append((xc, ps[jj, j], t[jj], tmid, width, p[jj, j]))
    return dict(t=t, x=x, p=p, pmax=pmax, tmax=t[k[0]], xmax=x[k[1]], sensors=sensors)


def tracer_measures(d, times=(1.0, 2.0, 4.0, 5.0, 8.0, 10.0, 15.0)):
    snaps = read_dump(os.path.join(d, "colon_peristalsis_tracer.dump"))
    res = []
    x0 = None
    snaps = [sc for sc in snaps if sc[0] * DT <= TMAX + 1e-9]
    for step, c in snaps:
        tt = step * DT
        xu = c["xu"]
        if x0 is None:
            x0 = xu.copy()
        if not any(abs(tt - w) < 1e-9 for w in (0.0,) + tuple(times)):
            continue
        xw = xu % L
        counts, _ = np.histogram(xw, bins=24, range=(0, L))
        frac = counts / len(xw)
        occ = frac >= 0.02
        cv = np.std(counts[occ]) / np.mean(counts[occ]) if occ.any() else float("nan")
        res.append(dict(t=tt, sx=np.std(xu), mean=np.mean(xu) - np.mean(x0), n=len(xu), sections=int(occ.sum()),
                        cv=cv, sy=np.std(c["y"]), sz=np.std(c["z"])))
    return res, (snaps[-1][0] * DT if snaps else 0.0)


def leak_measures(d):
    """Per snapshot of colon_peristalsis.dump: atoms, liquid particles farther from the
    axis than their ring's outermost membrane particle + 1 mm (leaked through the
    membrane network), and the mean y of the membrane (sag)."""
    path = os.path.join(d, "colon_peristalsis.dump")
    if not os.path.exists(path):
        return []
    out = []
    for step, c in read_dump(path):
        if step * DT > TMAX + 1e-9:
            continue
        typ = c["type"]
        r = np.hypot(c["y"], c["z"])
        mem = typ == 2
        ring = c["mol"][mem].astype(int)
        rmax = np.zeros(ring.max() + 2)
        np.maximum.at(rmax, ring, r[mem])
        liq = typ == 1
        k = (np.floor((c["x"][liq] % L) / (L / 100)) + 1).astype(int).clip(1, 100)
        leaked = int((r[liq] > rmax[k] + 1e-3).sum())
        out.append(dict(t=step * DT, natoms=len(typ), nliq=int(liq.sum()), leaked=leaked,
                        sag=float(np.mean(c["y"][mem]))))
    return out


def velocity_measures(d):
    v = read_table(os.path.join(d, "colon_peristalsis_vel.txt"))
    v = v[v[:, 0] * DT <= TMAX + 1e-9]
    t = v[:, 0] * DT
    k = np.argmax(np.abs(v[:, 1:3]).max(axis=1))
    peak = max(v[:, 1].max(), -v[:, 2].min())
    steps, a = read_chunks(os.path.join(d, "colon_peristalsis_axial.txt"))
    keep = steps * DT <= TMAX + 1e-9
    steps, a = steps[keep], a[keep]
    ta = steps * DT
    meanabs = np.abs(a[:, :, 3]).mean(axis=1)
    return dict(t=t, peak=peak, tpeak=t[k], vmax=v[:, 1], vmin=v[:, 2], rmin=v[:, 5],
                ta=ta, meanabs=meanabs, tend=t[-1])


def at(ts, vs, w):
    k = np.argmin(np.abs(ts - w))
    return vs[k] if abs(ts[k] - w) < 0.3 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("full")
    ap.add_argument("partial", nargs="?")
    ap.add_argument("--out")
    ap.add_argument("--png")
    ap.add_argument("--tmax", type=float, default=float("inf"),
                    help="leave out the filled run's records after this time (s)")
    a = ap.parse_args()
    global TMAX
    TMAX = a.tmax

    pf = probe_measures(a.full)
    vf = velocity_measures(a.full)
    tf, tend_tr = tracer_measures(a.full)
    lf = leak_measures(a.full)
    TMAX = float("inf")  # --tmax is the filled run's limit only
    vp = velocity_measures(a.partial) if a.partial else None
    tp = tracer_measures(a.partial)[0] if a.partial else []

    out = []
    w = out.append
    w("## colon_peristalsis: thesis chapter 4 measures (tools/thesis/colon_peristalsis_analysis.py)")
    w("")
    w(f"Completely filled run: {vf['tend']:.2f} s simulated (analysed)" +
      (f"; 40 % run: {vp['tend']:.2f} s" if vp else "") + ".")
    w("")
    w("| measure | thesis | this run | verdict |")
    w("|---|---|---|---|")
    w(f"| max probe pressure, filled (Pa) | 1,260 | {pf['pmax']:.4g} (bin x = {pf['xmax']:.4f} m, t = {pf['tmax']:.2f} s) | "
      + ("not comparable: the contraction's middle has crossed no sensor yet" if not pf["sensors"]
         else ("same order" if 300 < pf['pmax'] < 5000 else "differs")) + " |")
    if pf["sensors"]:
        s = max(pf["sensors"], key=lambda r: r[1])
        w(f"| normalised peak p* at sensors the contraction crossed | 1 (by definition), peak like manometry | "
          + ", ".join(f"x={r[0]:.4f}: {r[1]:.2f} at {r[2]:.2f} s (mid-contraction {r[3]:.2f} s, width {r[4]:.2f} s)"
                      for r in pf["sensors"]) + " | see README |")
    if a.partial:
        pp = probe_measures(a.partial)
        w(f"| max probe pressure, 40 % (Pa) | - | {pp['pmax']:.4g} (bin x = {pp['xmax']:.4f} m, t = {pp['tmax']:.2f} s) | - |")
    w(f"| min membrane radius, filled (m) | full occlusion (probe on the axis) | {vf['rmin'].min():.4g} | "
      + ("occludes" if vf['rmin'].min() < 0.006 else "partial") + " |")
    for r in tf:
        if r["t"] == 0:
            continue
        w(f"| tracers filled at {r['t']:.0f} s: axial std (cm), sections >= 2 %, CV over them | uniform after 15 s | "
          f"{100 * r['sx']:.2f}, {r['sections']}, {r['cv']:.2f} | - |")
    for r in tp:
        if r["t"] == 0:
            continue
        w(f"| tracers 40 % at {r['t']:.0f} s: axial std (cm), sections >= 2 %, CV | patchy at 15 s | "
          f"{100 * r['sx']:.2f}, {r['sections']}, {r['cv']:.2f} | - |")
    t0 = [r for r in tf if r["t"] == 0]
    if t0:
        w(f"| tracers at 0 s: axial std (cm), sections | - | {100 * t0[0]['sx']:.2f}, {t0[0]['sections']} | - |")
    for r in lf:
        if r["t"] == 0:
            continue
        w(f"| filled at {r['t']:.1f} s: liquid outside the membrane / liquid, atoms left, membrane mean y (mm) "
          f"| - (a closed wall) | {r['leaked']} / {r['nliq']}, {r['natoms']}, {1e3 * r['sag']:.2f} | "
          + ("leaks" if r["leaked"] > 0 else "closed") + " |")
    w(f"| peak axial velocity of the liquid, filled (m/s) | - | {vf['peak']:.4g} at {vf['tpeak']:.2f} s | - |")
    if vp:
        ratio = vf["peak"] / vp["peak"]
        w(f"| peak axial velocity, 40 % (m/s) | - | {vp['peak']:.4g} at {vp['tpeak']:.2f} s | - |")
        w(f"| peak axial velocity ratio filled / 40 %, each over its whole run | ~2 | {ratio:.2f} | "
          + ("matches" if 1.5 <= ratio <= 2.5 else "differs (unequal run lengths)") + " |")
        tc = min(vf["tend"], vp["tend"])
        pk = lambda v: max(v["vmax"][v["t"] <= tc + 1e-9].max(), -v["vmin"][v["t"] <= tc + 1e-9].min())
        r2 = pk(vf) / pk(vp)
        w(f"| peak axial velocity ratio filled / 40 % over the common 0-{tc:.2f} s | ~2 | {r2:.2f} "
          f"({pk(vf):.3g} / {pk(vp):.3g} m/s) | " + ("matches" if 1.5 <= r2 <= 2.5 else "differs") + " |")
        for tt in (1.0, 2.0, 5.0, 10.0):
            a1, a2 = at(vf["ta"], vf["meanabs"], tt), at(vp["ta"], vp["meanabs"], tt)
            if not (np.isfinite(a1) and np.isfinite(a2)):
                continue
            w(f"| mean abs axial velocity along the colon at {tt:.0f} s, filled / 40 % (mm/s) | 40 % about half of filled | "
              f"{1e3 * a1:.3g} / {1e3 * a2:.3g} (ratio {a1 / a2:.2f}) | - |")
    for tt in (10.0, 20.0):
        if not np.isfinite(at(vf['ta'], vf['meanabs'], tt)):
            continue
        w(f"| mean abs axial velocity, filled, at {tt:.0f} s (mm/s) | rises ~40 % from 10 to 20 s | "
          f"{1e3 * at(vf['ta'], vf['meanabs'], tt):.3g} | - |")
    text = "\n".join(out) + "\n"
    sys.stdout.write(text)
    if a.out:
        open(a.out, "w").write(text)
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
        for j, xc in enumerate(pf["x"]):
            if 0.03 < xc < 0.16:
                ax[0].plot(pf["t"], pf["p"][:, j] / pf["pmax"], lw=0.8, label=f"x = {xc:.4f} m")
        ax[0].set_xlabel("t (s)")
        ax[0].set_ylabel("p / p_max")
        ax[0].set_title(f"probe, filled (p_max = {pf['pmax']:.3g} Pa)")
        ax[0].legend(fontsize=7)
        ax[1].plot(vf["t"], vf["vmax"], label="filled max vx")
        if vp:
            ax[1].plot(vp["t"], vp["vmax"], label="40 % max vx")
        ax[1].set_xlabel("t (s)")
        ax[1].set_ylabel("m/s")
        ax[1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(a.png, dpi=80)


if __name__ == "__main__":
    main()
