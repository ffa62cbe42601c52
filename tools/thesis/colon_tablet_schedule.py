#!/usr/bin/env python3
"""Motility schedules of the chapter-5 colon model (inputs/colon_tablet.in).

The thesis' Figure 5.4 (the timing of each action) is not in its text; Table 5.5 gives
per pattern the number of sections, the motility index MI, the specific motility index
SMI = MI / sections, the occlusion velocities, the wave travel speed and the occlusion
degree of every action. This tool holds our reconstruction of the five two-minute
schedules as blocks (section, start, end, OD, occlusion velocity) and prints the deck's
schedule lines: per section k one equal-style line
    variable odK equal OD*(v_tt>=START)*(v_tt<END)+...
(the occlusion degree the section is driven to, 0 when at rest) and one line
    variable voK equal V*(v_tt>=START)*(v_tt<END)+...
(the occlusion velocity in m/s, same windows). A wave is a staircase: section j of a
wave starting at t0 over sections a..b is active from t0 + |j - a| * dwell for `hold`
seconds, with dwell = section length / wave speed (the table's speed, exactly).
MI = sum over blocks of duration x sections (the limit t_iv -> 0 of eq. 5.13: the time
integral of the number of active sections); single-contraction durations absorb the
fraction so that MI equals Table 5.5 exactly.

Why not the thesis' 20-s intervals: its worked example (L1163) counts the sections active
in each 20-s interval, and every MI of Table 5.5 is a multiple of 20. With the table's
wave speeds that count cannot be met: the Comparison pattern's seven waves (0.85 cm/s,
8.57 cm sections: 10.08 s per section) touch at least three section-intervals each, 21
cells or 420 segment s > 300, and a one-section wave is no wave. The continuous form is
the same sum (eq. 5.13) with t_iv -> 0; tests/thesis.rs prints the 20-s count beside it.
Choices the thesis leaves open, made here: sections touched by each single contraction
and the start of every action; a wave's band is one section (hold = dwell), except
CPPW, a single wave over the whole tube per two minutes ("only one wave is travelling
from one end of the colon to the other", L1294) whose sections stay contracted 40 s.

Usage: python3 tools/thesis/colon_tablet_schedule.py   (prints the lines and MI/SMI)
"""

L = 0.60  # tube length, m

TABLE = {  # Table 5.5: sections, MI, SMI
    "baseline": (9, 140, 16),
    "peg": (7, 460, 66),
    "maltose": (6, 380, 63),
    "comparison": (7, 300, 43),
    "cppw": (7, 280, 40),
}


def wave(blocks, a, b, t0, dwell, hold, od, v, name):
    step = 1 if b >= a else -1
    for i, s in enumerate(range(a, b + step, step)):
        blocks.append((s, t0 + i * dwell, t0 + i * dwell + hold, od, v, name))


def single(blocks, a, b, t0, d, od, v, name):
    for s in range(a, b + 1):
        blocks.append((s, t0, t0 + d, od, v, name))


def schedules():
    out = {}
    # Baseline: 9 sections, wave 0.9 cm/s (occlusion 0.1 cm/s), singles OD 25 %, wave OD 20 %
    n = 9; dw = (L / n) / 0.009; b = []
    wave(b, 1, 4, 60.0, dw, dw, 0.20, 0.001, "A1")
    single(b, 1, 2, 5.0, 15.0, 0.25, 0.001, "S1")
    single(b, 3, 3, 30.0, 15.0, 0.25, 0.001, "S2")
    single(b, 6, 7, 90.0, 20.0, 0.25, 0.001, "S3")
    rest = 140.0 - 4 * dw - 30.0 - 15.0 - 40.0
    single(b, 2, 2, 92.0, rest, 0.25, 0.001, "S4")
    out["baseline"] = (n, b)
    # PEG: 7 sections, waves 2.5 cm/s (occlusion 2.3 cm/s), singles OD 60 % (0.1 cm/s)
    n = 7; dw = (L / n) / 0.025; b = []
    wave(b, 1, 7, 0.0, dw, dw, 0.75, 0.023, "A1")
    single(b, 1, 3, 24.0, 30.0, 0.60, 0.001, "S1")
    wave(b, 7, 4, 24.0, dw, dw, 0.75, 0.023, "R1")
    single(b, 4, 7, 40.0, 30.0, 0.60, 0.001, "S2")
    wave(b, 1, 3, 56.0, dw, dw, 0.55, 0.023, "A2")
    wave(b, 1, 3, 70.0, dw, dw, 0.40, 0.023, "A3")
    single(b, 4, 7, 75.0, 30.0, 0.60, 0.001, "S3")
    wave(b, 3, 1, 84.0, dw, dw, 0.40, 0.023, "R2")
    rest = (460.0 - (7 + 4 + 3 + 3 + 3) * dw - 90.0 - 120.0 - 120.0) / 3
    single(b, 1, 3, 96.0, rest, 0.60, 0.001, "S4")
    out["peg"] = (n, b)
    # Maltose: 6 sections, same actions as PEG
    n = 6; dw = (L / n) / 0.025; b = []
    wave(b, 1, 6, 0.0, dw, dw, 0.75, 0.023, "A1")
    single(b, 1, 3, 24.0, 26.0, 0.60, 0.001, "S1")
    wave(b, 6, 4, 24.0, dw, dw, 0.75, 0.023, "R1")
    single(b, 4, 6, 40.0, 26.0, 0.60, 0.001, "S2")
    wave(b, 1, 3, 54.0, dw, dw, 0.55, 0.023, "A2")
    wave(b, 1, 3, 70.0, dw, dw, 0.40, 0.023, "A3")
    wave(b, 3, 1, 86.0, dw, dw, 0.40, 0.023, "R2")
    single(b, 1, 3, 100.0, 20.0, 0.60, 0.001, "S4")
    rest = (380.0 - (6 + 3 + 3 + 3 + 3) * dw - 78.0 - 78.0 - 60.0) / 3
    single(b, 4, 6, 72.0, rest, 0.60, 0.001, "S3")
    out["maltose"] = (n, b)
    # Comparison: 7 sections, waves 0.85 cm/s (occlusion 0.8), singles 0.25 cm/s
    n = 7; dw = (L / n) / 0.0085; b = []
    wave(b, 1, 2, 0.0, dw, dw, 0.40, 0.008, "A1")
    wave(b, 2, 1, 2 * dw, dw, dw, 0.40, 0.008, "R1")
    wave(b, 3, 4, 0.0, dw, dw, 0.55, 0.008, "A2")
    wave(b, 4, 3, 22.0, dw, dw, 0.75, 0.008, "R2")
    wave(b, 5, 6, 40.0, dw, dw, 0.75, 0.008, "A3")
    wave(b, 6, 5, 62.0, dw, dw, 0.40, 0.008, "R3")
    wave(b, 6, 7, 90.0, dw, dw, 0.40, 0.008, "A4")
    single(b, 1, 1, 45.0, 25.0, 0.30, 0.0025, "S1")
    single(b, 2, 2, 45.0, 25.0, 0.50, 0.0025, "S2")
    single(b, 3, 3, 50.0, 25.0, 0.60, 0.0025, "S3")
    single(b, 4, 4, 50.0, 25.0, 0.40, 0.0025, "S4")
    single(b, 7, 7, 20.0, 25.0, 0.50, 0.0025, "S5")
    rest = 300.0 - 14 * dw - 125.0
    single(b, 3, 3, 85.0, rest, 0.30, 0.0025, "S6")
    out["comparison"] = (n, b)
    # CPPW: 7 sections, one antegrade wave 1.0 cm/s (occlusion 0.1 cm/s), OD 40 %,
    # each section contracted for 40 s as the wave passes
    n = 7; dw = (L / n) / 0.010; b = []
    wave(b, 1, 7, 0.0, dw, 40.0, 0.40, 0.001, "A2")
    out["cppw"] = (n, b)
    return out


def check(n, blocks):
    for s, t0, t1, *_ in blocks:
        assert 1 <= s <= n and 0 <= t0 < t1 <= 120.0 + 1e-9, (s, t0, t1)
    for s in range(1, n + 1):
        w = sorted((t0, t1) for q, t0, t1, *_ in blocks if q == s)
        for (a0, a1), (b0, b1) in zip(w, w[1:]):
            assert a1 <= b0 + 1e-9, f"section {s}: {a0}-{a1} overlaps {b0}-{b1}"


def lines(n, blocks):
    out = []
    for s in range(1, 10):
        mine = sorted((t0, t1, od, v) for q, t0, t1, od, v, _ in blocks if q == s)
        if not mine:
            out.append(f"variable        od{s} equal 0")
            out.append(f"variable        vo{s} equal 0")
            continue
        od = "+".join(f"{o:.2f}*(v_tt>={t0:.10g})*(v_tt<{t1:.10g})" for t0, t1, o, v in mine)
        vo = "+".join(f"{v:g}*(v_tt>={t0:.10g})*(v_tt<{t1:.10g})" for t0, t1, o, v in mine)
        out.append(f"variable        od{s} equal {od}")
        out.append(f"variable        vo{s} equal {vo}")
    return out


if __name__ == "__main__":
    for name, (n, blocks) in schedules().items():
        check(n, blocks)
        mi = sum(t1 - t0 for _, t0, t1, *_ in blocks)
        print(f"# {name}: {n} sections, MI {mi:.9f}, SMI {mi / n:.3f} (Table 5.5: {TABLE[name]})")
        print(f"label           pat_{name}")
        print(f"variable        nsec equal {n}")
        for l in lines(n, blocks):
            print(l)
        print("jump            SELF pat_done")
