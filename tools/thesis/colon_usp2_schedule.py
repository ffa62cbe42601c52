#!/usr/bin/env python3
"""The two-minute motility schedules of inputs/colon_usp2.in (thesis Table 5.5,
'Stimulant PEG' and 'Stimulant Maltose'), reconstructed: the thesis' Figure 5.4
with the timing is not in the text, so these schedules are built to reproduce
Table 5.5's motility index MI, specific motility index SMI (= MI / sections),
the number of actions, their occlusion degrees, wave speed (2.5 cm/s) and
occlusion velocities (2.3 cm/s for waves, 0.1 cm/s for single contractions).

`python3 tools/thesis/colon_usp2_schedule.py` prints, per pattern, the LAMMPS
lines of the deck (one equal-style variable per section: the fraction of the
ring radius by which that section is pulled in at time t%120) and MI/SMI
checked on a 1 ms grid; `--check` only prints the MI/SMI table.
stdlib only.
"""
import math
import sys

R = 6.28e-3 / (2 * math.sin(math.pi / 25))   # ring radius: chord of 25 particles = r0
V_WAVE = 0.025          # wave travel velocity [m/s] (Table 5.5)
VOCC_WAVE = 0.023       # occlusion velocity, waves [m/s]
VOCC_SINGLE = 0.001     # occlusion velocity, single contractions [m/s]
L = 100 * 6.28e-3       # tube length [m] (100 rings)

# The waves follow each other without two actions on one section at a time:
# with tau = section length / wave speed and w the time a wave keeps a section
# contracted, A1 starts at 0, R1 when A1 has left the section next to its start
# (4 tau + w), A2 when R1 has left (9 tau + 2 w), A3 one window behind A2
# (8 tau + 3 w), R2 when A3 has left (12 tau + 4 w); the single contractions sit
# in sections left idle. The singles' duration is solved for (bisection) so that
# the motility index (active sections, union over overlapping actions,
# integrated over the two minutes) equals Table 5.5's MI.
# (kind, sections in order of travel, start [s] as a function of (tau, w), OD)
PATTERNS = {
    "peg": {
        "nsec": 7, "mi": 460, "smi": 66, "wave_w": 11.5, "solve": "single",
        "actions": [
            ("antegrade", [1, 2, 3, 4, 5, 6], lambda t, w: 0.0, 0.75),
            ("retrograde", [7, 6, 5, 4, 3, 2], lambda t, w: 4 * t + w, 0.75),
            ("antegrade", [2, 3, 4, 5, 6, 7], lambda t, w: 9 * t + 2 * w, 0.55),
            ("antegrade", [1, 2, 3, 4, 5, 6], lambda t, w: 8 * t + 3 * w, 0.40),
            ("retrograde", [7, 6, 5, 4, 3, 2], lambda t, w: 12 * t + 4 * w, 0.40),
            ("single", [1], lambda t, w: w + 1.0, 0.60),
            ("single", [7], lambda t, w: 4 * t + 2 * w + 1.0, 0.60),
            ("single", [4], lambda t, w: 7 * t + 2 * w, 0.60),
            ("single", [1], lambda t, w: 8 * t + 4 * w, 0.60),
        ],
    },
    # maltose: six sections are too long for five waves one after the other at
    # 2.5 cm/s, so pairs of waves run at once from both ends (antegrade from section
    # 1, retrograde from section 6) and pass each other in the middle; the
    # singles last 20 s and the waves' window w is solved for instead.
    "maltose": {
        "nsec": 6, "mi": 380, "smi": 63, "single": 20.0, "solve": "wave",
        "actions": [
            ("antegrade", [1, 2, 3, 4, 5, 6], lambda t, w: 0.0, 0.75),
            ("retrograde", [6, 5, 4, 3, 2, 1], lambda t, w: 0.0, 0.75),
            ("antegrade", [1, 2, 3, 4, 5, 6], lambda t, w: 5 * t + w + 2.0, 0.55),
            ("retrograde", [6, 5, 4, 3, 2, 1], lambda t, w: 5 * t + w + 2.0, 0.40),
            ("antegrade", [1, 2, 3, 4, 5, 6], lambda t, w: 10 * t + 2 * w + 4.0, 0.40),
            ("single", [2], lambda t, w: 10 * t + 2 * w + 4.0 + t + w, 0.60),
            ("single", [5], lambda t, w: 10 * t + 2 * w + 4.0 + t + w, 0.60),
            ("single", [3], lambda t, w: 10 * t + 2 * w + 4.0 + 2 * t + w + 0.5, 0.60),
            ("single", [6], lambda t, w: 10 * t + 2 * w + 4.0 + 5 * t + w - 3.0, 0.60),
        ],
    },
}


def windows(p, x):
    """Per section: list of (on, off, depth, ramp) windows, times in [0, 120), with
    the solved-for duration x (singles' duration, or waves' window)."""
    single = x if p["solve"] == "single" else p["single"]
    wave_w = x if p["solve"] == "wave" else p["wave_w"]
    ls = L / p["nsec"]
    out = {k: [] for k in range(1, p["nsec"] + 1)}
    tau = ls / V_WAVE
    for kind, secs, start, od in p["actions"]:
        w = wave_w if kind != "single" else single
        t0 = start(tau, wave_w)
        depth = 1.0 - math.sqrt(1.0 - od)           # fraction of R pulled in
        vocc = VOCC_SINGLE if kind == "single" else VOCC_WAVE
        ramp = depth * R / vocc
        for n, k in enumerate(secs):
            on = t0 + n * ls / V_WAVE if kind != "single" else t0
            out[k].append((round(on, 3), round(on + w, 3), round(depth, 4), round(ramp, 3)))
    return out


def motility_index(p, single, dt=1e-3):
    """MI = sum over time of the number of active sections (section.s)."""
    win = windows(p, single)
    n = int(round(120 / dt))
    mi = 0
    overlap = 0
    for i in range(n):
        t = (i + 0.5) * dt
        act = [sum(1 for (a, b, _, _) in ws if a <= t < b) for ws in win.values()]
        mi += sum(1 for c in act if c > 0)
        overlap += sum(1 for c in act if c > 1)
    return mi * dt, overlap * dt


def solve_single(p):
    """The solved-for duration (to 1 ms) that gives Table 5.5's MI."""
    lo, hi = 1.0, 60.0 if p["solve"] == "single" else 30.0
    while hi - lo > 1e-3:
        mid = 0.5 * (lo + hi)
        if motility_index(p, mid, dt=5e-3)[0] < p["mi"]:
            lo = mid
        else:
            hi = mid
    return round(0.5 * (lo + hi), 3)


def deck_lines(name, single):
    p = PATTERNS[name]
    lines = []
    for k, ws in windows(p, single).items():
        terms = []
        for a, b, d, r in ws:
            u = f"(v_tt-{a:g})/{r:g}"
            terms.append(f"(v_tt>={a:g})*(v_tt<{b:g})*{d:g}*(({u}<1)*{u}+({u}>=1))")
        lines.append(f"variable dr{k} equal " + ("+".join(terms) if terms else "0.0"))
    return lines


if __name__ == "__main__":
    for name, p in PATTERNS.items():
        single = solve_single(p)
        mi, ov = motility_index(p, single)
        late = [b for ws in windows(p, single).values() for (_, b, _, _) in ws if b > 120.0]
        assert not late, f"{name}: a window ends after 120 s: {late}"
        what = "single contractions" if p["solve"] == "single" else "wave window"
        print(f"# {name}: sections {p['nsec']}, {what} {single:g} s, "
              f"MI {mi:.2f} (thesis {p['mi']}), SMI {mi / p['nsec']:.2f} (thesis {p['smi']}), "
              f"overlapping section.s {ov:.1f}")
        if "--check" not in sys.argv:
            for line in deck_lines(name, single):
                print(line)
