#!/usr/bin/env python3
"""Where the SPH pair kernel stands against this CPU (issue 10's roofline).

Measures, in one invocation:

* the machine: one core's f64 peak (numpy's dgemm, OpenBLAS on one thread, which
  runs close to the FMA units' limit) and one core's memory bandwidth (a numpy
  triad a = b + s c over arrays far beyond the caches, counted as 3 x 8 bytes per
  element);
* the kernel: `tools/bench/sph_bench.in -var rhosum 0` (sph/taitwater/morris alone,
  the density by the continuity equation, so that the Pair section is one pass over
  the half list), with 5 % disorder, in rlmp and in LAMMPS, one thread / one rank;
  the Pair section's time over (steps x half-list pairs) is the time per list pair.

and prints the kernel's cost per pair against the two limits:

* compute: the Morris + Tait pair is 61 flops (27 multiplies, 34 adds, 1 sqrt
  counted as one; the roofline study's count, `../shared/docs/perf-roofline.md`);
  rlmp's kernel is branch-free, so it spends them on every list pair, the skin's
  included. Bound = 61 / peak.
* memory: a pair reads the neighbour's packed record (64 bytes: x, v, two scalars),
  reads and writes its accumulator (2 x 40 bytes: f, drho, de) and reads an 8-byte
  list entry: 152 bytes. Were none of it reused from cache, the bound would be
  152 B / bandwidth; every j is reused by its other neighbours while in cache, so the
  real traffic beyond the caches is a small part of that.

Usage: .venv/bin/python tools/bench/roofline.py [-n CELLS] [-s STEPS] [--h H]
       [-r REPEATS] [--rlmp EXE] [--lmp EXE]
Needs numpy (tools/install_report_deps.sh) and the reference LAMMPS
(tools/install_lammps.sh). Writes the table to standard output.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DECK = ROOT / "tools" / "bench" / "sph_bench.in"
FLOPS_PER_PAIR = 61
BYTES_PER_PAIR = 64 + 2 * 40 + 8


def peak_gflops(repeats: int) -> float:
    """One core's f64 rate of a large dgemm (best of `repeats`), in GFLOP/s."""
    code = (
        "import numpy as np, time\n"
        "n = 2048\n"
        "a = np.random.rand(n, n); b = np.random.rand(n, n)\n"
        "a @ b\n"
        "best = 1e9\n"
        f"for _ in range({repeats}):\n"
        "    t = time.perf_counter(); a @ b; best = min(best, time.perf_counter() - t)\n"
        "print(2 * n**3 / best / 1e9)\n"
    )
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True,
                         capture_output=True, text=True).stdout
    return float(out.strip())


def bandwidth_gbs(repeats: int) -> float:
    """One core's triad bandwidth a = b + s c over 3 x 256 MB (best), in GB/s."""
    import numpy as np

    n = 32 * 1024 * 1024
    b = np.random.rand(n)
    c = np.random.rand(n)
    a = b.copy()  # touched, so no page is first faulted in the timed loop
    best = 1e9
    for _ in range(repeats + 1):  # the first round warms up
        t = time.perf_counter()
        np.multiply(c, 3.0, out=a)
        np.add(a, b, out=a)
        best = min(best, time.perf_counter() - t)
    # multiply: read c, write a; add: read a, b, write a: 5 x 8 bytes per element
    return 5 * 8 * n / best / 1e9


def run_deck(cmd: list[str], env: dict, cwd: Path) -> str:
    r = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"ERROR: {' '.join(cmd)} failed:\n{r.stdout[-2000:]}{r.stderr[-2000:]}")
    return r.stdout


def pair_stats(out: str) -> tuple[float, float, int, int]:
    """(loop seconds, Pair seconds, steps, half-list pairs) of the last run."""
    loop = re.findall(r"^Loop time of (\S+) on \d+ procs for (\d+) steps", out, re.M)
    pair = re.findall(r"^Pair\s+\|\s+\S+\s+\|\s+(\S+)", out, re.M)
    nb = re.findall(r"^Total # of neighbors = (\d+)", out, re.M)
    if not (loop and pair and nb):
        raise SystemExit("ERROR: no Loop time / Pair / Total # of neighbors line in the output")
    return float(loop[-1][0]), float(pair[-1]), int(loop[-1][1]), int(nb[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=37, help="lattice cells per side (37: 50,653)")
    ap.add_argument("-s", type=int, default=100, help="time steps")
    ap.add_argument("--h", type=float, default=2.0, help="kernel radius in spacings")
    ap.add_argument("-r", type=int, default=3, help="repeats (best kept)")
    ap.add_argument("--rlmp", default=str(ROOT / "target" / "release" / "rlmp"))
    ap.add_argument("--lmp", default=str(ROOT / ".venv" / "bin" / "lmp"))
    a = ap.parse_args()

    peak = peak_gflops(a.r)
    bw = bandwidth_gbs(a.r)
    args = ["-in", str(DECK), "-var", "rhosum", "0", "-var", "disorder", "0.05",
            "-var", "n", str(a.n), "-var", "steps", str(a.s), "-var", "h", str(a.h)]
    env = dict(os.environ, RAYON_NUM_THREADS="1", OMP_NUM_THREADS="1")
    best = {}
    with tempfile.TemporaryDirectory() as d:
        for _ in range(a.r):  # interleaved
            for name, exe in (("LAMMPS", a.lmp), ("rlmp", a.rlmp)):
                st = pair_stats(run_deck([exe] + args + ["-log", "none"], env, Path(d)))
                if name not in best or st[1] < best[name][1]:
                    best[name] = st
    print(f"# Roofline of the Morris + Tait pair kernel "
          f"(sph_bench.in -var rhosum 0, {a.n}^3 particles, 5 % disorder, h = {a.h} "
          f"spacings, {a.s} steps, one thread / one rank, best of {a.r})")
    print()
    print(f"machine: f64 peak {peak:.1f} GFLOP/s per core (dgemm), "
          f"memory {bw:.1f} GB/s per core (triad)")
    print(f"bounds per list pair: compute {FLOPS_PER_PAIR} flops / peak = "
          f"{FLOPS_PER_PAIR / peak:.2f} ns; memory, were nothing reused, "
          f"{BYTES_PER_PAIR} B / bandwidth = {BYTES_PER_PAIR / bw:.2f} ns")
    print()
    print("| code | loop s | Pair s | list pairs | ns per list pair | GFLOP/s | % of peak |")
    print("|---|---|---|---|---|---|---|")
    for name, (loop, pair, steps, pairs) in best.items():
        ns = pair / (steps * pairs) * 1e9
        gf = FLOPS_PER_PAIR / ns
        print(f"| {name} | {loop:.3f} | {pair:.3f} | {pairs} | {ns:.2f} | {gf:.1f} | "
              f"{100 * gf / peak:.0f} % |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
