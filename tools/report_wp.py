#!/usr/bin/env python3
"""Work–precision report (issue 9, report 2): error against an exact solution
versus wall-clock time, for rlmp and for the reference LAMMPS.

Each scene is one parametrised plain-LAMMPS deck under tests/decks/wp/, which
both programs run unchanged (`-var res N -var dt X`); this tool runs it over
several resolutions and time steps, measures the error of the final state
against the scene's exact solution, and writes

    <out>/WP.md    a markdown table (scene, program, resolution, dt, steps,
                   atoms, wall time, loop time, error) and the verdict lines
    <out>/wp.csv   the same numbers at full precision
    <out>/wp_paired.md  the two programs side by side, one row per point
                   (also appended to WP.md)
    <out>/wp.png   log-log error against wall time (left) and against the
                   run loop's time (right): one marker per program, one colour
                   per scene

The scenes and their errors (all dimensionless):

    heat        SPH heat conduction (sph/heatconduction, 2D bar, h = 2 dx as in
                LAMMPS's example), against e = 1.5 + 0.5 erf((x - x0)/sqrt(4 D t)):
                max |e - exact| over the particles (the jump is 1)
    heat h=3dx  the same with h = 3 dx (scene heat3)
    poiseuille  start-up of plane Poiseuille flow (sph/taitwater/morris between
                stationary wall particles, fix gravity), against the transient
                series of Morris, Fox & Zhu (1997): RMS of vx - exact over the
                fluid particles / the steady maximum F L^2 / (8 nu)
    shock       shock tube (sph/idealgas + sph/rhosum), against the exact
                Riemann solution (gamma = 1.4, solved here): L1 error of the
                density over |x| < 25, volume-weighted (sum |rho - exact| m/rho
                / sum m/rho)
    rigid fall  a rigid body under fix gravity: |xcm - (xcm0 + v0 t + g t^2/2)|
                / the distance travelled
    rigid spin  the same runs: a torque-free symmetric top, max over the atoms
                of |r - xcm - exact| / the body's half-length (2)

With --mixed, rlmp also runs each point with `-sf mixed` (issue 10: the SPH pair
sweep in mixed precision, f32 lanes and f64 accumulation) as a third program,
`rlmp-mixed` (triangles in the plot; its own columns in wp_paired.md, and a verdict
line per scene: its error and loop time against rlmp's). Scenes whose pair style
has no mixed variant (heat: sph/heatconduction alone; shock; rigid) run in double
precision there (rlmp's setup line says so), so only poiseuille differs.

Time: `wall` is the whole process (start-up, setup, output), `loop` the sum of
the log's "Loop time of" lines. rlmp runs with RAYON_NUM_THREADS=1, LAMMPS as
one process (1 MPI rank, OMP_NUM_THREADS=1). Runs of the two programs are
interleaved point by point; with -r N each point is run N times and the
fastest wall time is kept (the error is the same every time).

Usage:
    .venv/bin/python tools/report_wp.py [--out DIR] [--scenes heat,shock,...]
                                        [--quick] [-r N] [--no-lmp] [--keep]
                                        [--mixed]
(also `tools/report.py wp ...`). $RLMP and $LMP override the programs
(tools/report_common.py: rlmp_exe(), lmp_exe()).
"""


import argparse
import math
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import report_common as rc  # noqa: E402


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# ------------------------------------------------------------------ exact solutions

def erf(x):
    """math.erf over a numpy array."""
    return np.vectorize(math.erf)(x)


def heat_exact(x, t, x0, d=1.0e-4):
    """The erf solution of a unit jump (1 -> 2 at x0) diffusing with D = d."""
    return 1.5 + 0.5 * erf((x - x0) / math.sqrt(4.0 * d * t))


def poiseuille_exact(y, t, f=1.0, width=1.0, nu=1.0, terms=200):
    """Start-up of plane Poiseuille flow from rest (Morris, Fox & Zhu 1997, eq. 22,
    with the sign that makes the flow follow the force): walls at y = 0 and y = L."""
    y = np.asarray(y, dtype=float)
    v = f / (2.0 * nu) * y * (width - y)
    for n in range(terms):
        k = 2 * n + 1
        v = v - (4.0 * f * width ** 2 / (nu * math.pi ** 3 * k ** 3)
                 * np.sin(k * math.pi * y / width)
                 * math.exp(-k * k * math.pi ** 2 * nu * t / width ** 2))
    return v


@dataclass
class GasState:
    rho: float
    u: float
    p: float


def riemann_star(left: GasState, right: GasState, gamma: float = 1.4):
    """Pressure and velocity of the star region of the ideal-gas Riemann problem
    (Toro, Riemann Solvers and Numerical Methods for Fluid Dynamics, ch. 4:
    Newton iteration on f_L(p) + f_R(p) + u_R - u_L = 0)."""
    def fk(p, s):
        c = math.sqrt(gamma * s.p / s.rho)
        if p > s.p:  # shock
            a = 2.0 / ((gamma + 1.0) * s.rho)
            b = (gamma - 1.0) / (gamma + 1.0) * s.p
            q = math.sqrt(a / (p + b))
            return (p - s.p) * q, q * (1.0 - 0.5 * (p - s.p) / (p + b))
        # rarefaction
        r = (p / s.p) ** ((gamma - 1.0) / (2.0 * gamma))
        return (2.0 * c / (gamma - 1.0) * (r - 1.0),
                1.0 / (s.rho * c) * (p / s.p) ** (-(gamma + 1.0) / (2.0 * gamma)))

    du = right.u - left.u
    p = max(1e-12, 0.5 * (left.p + right.p))
    for _ in range(100):
        fl, dfl = fk(p, left)
        fr, dfr = fk(p, right)
        pn = p - (fl + fr + du) / (dfl + dfr)
        pn = max(pn, 1e-12)
        if abs(pn - p) <= 1e-14 * 0.5 * (pn + p):
            p = pn
            break
        p = pn
    fl, _ = fk(p, left)
    fr, _ = fk(p, right)
    return p, 0.5 * (left.u + right.u) + 0.5 * (fr - fl)


def riemann_density(x, t, left: GasState, right: GasState, x0=0.0, gamma=1.4):
    """Density of the exact ideal-gas Riemann solution at positions x, time t > 0
    (Toro's sampling, section 4.5)."""
    ps, us = riemann_star(left, right, gamma)
    g = gamma
    gm, gp = g - 1.0, g + 1.0
    cl = math.sqrt(g * left.p / left.rho)
    cr = math.sqrt(g * right.p / right.rho)
    out = np.empty(len(x))
    for k, xi in enumerate(np.asarray(x, dtype=float)):
        s = (xi - x0) / t
        if s <= us:  # left of the contact
            if ps > left.p:  # left shock
                sl = left.u - cl * math.sqrt(gp / (2 * g) * ps / left.p + gm / (2 * g))
                out[k] = left.rho if s <= sl else left.rho * (
                    (ps / left.p + gm / gp) / (gm / gp * ps / left.p + 1.0))
            else:  # left rarefaction
                shl = left.u - cl
                csl = cl * (ps / left.p) ** (gm / (2 * g))
                stl = us - csl
                if s <= shl:
                    out[k] = left.rho
                elif s >= stl:
                    out[k] = left.rho * (ps / left.p) ** (1.0 / g)
                else:
                    out[k] = left.rho * (2 / gp + gm / (gp * cl) * (left.u - s)) ** (2 / gm)
        else:  # right of the contact
            if ps > right.p:  # right shock
                sr = right.u + cr * math.sqrt(gp / (2 * g) * ps / right.p + gm / (2 * g))
                out[k] = right.rho if s >= sr else right.rho * (
                    (ps / right.p + gm / gp) / (gm / gp * ps / right.p + 1.0))
            else:  # right rarefaction
                shr = right.u + cr
                csr = cr * (ps / right.p) ** (gm / (2 * g))
                str_ = us + csr
                if s >= shr:
                    out[k] = right.rho
                elif s <= str_:
                    out[k] = right.rho * (ps / right.p) ** (1.0 / g)
                else:
                    out[k] = right.rho * (2 / gp - gm / (gp * cr) * (right.u - s)) ** (2 / gm)
    return out


def rotation(axis, phi):
    """The rotation matrix about a unit axis by phi (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(phi) * k + (1 - math.cos(phi)) * (k @ k)


# ------------------------------------------------------------------ scenes

@dataclass
class Point:
    """One run of a scene's deck: its resolution (None: the scene has none), dt,
    and which series it belongs to ("res": resolution varied at a fixed dt rule,
    "dt": dt varied at one resolution)."""
    res: object
    dt: float
    series: str


def _last(snaps):
    if not snaps:
        raise ValueError("no snapshot in the dump")
    return snaps[-1]


def heat_error(scratch: Path, p: Point, tend: float, label: str = "heat") -> dict:
    s = _last(rc.parse_dump(scratch / "heat.dump"))
    dx = 0.6 / p.res
    x0 = (p.res / 2 - 0.5) * dx
    x = s.column("x")
    e = s.column("c_ie_atom")
    return {label: float(np.max(np.abs(e - heat_exact(x, tend, x0))))}


def heat3_error(scratch: Path, p: Point, tend: float) -> dict:
    return heat_error(scratch, p, tend, "heat h=3dx")


def poiseuille_error(scratch: Path, p: Point, tend: float) -> dict:
    s = _last(rc.parse_dump(scratch / "poiseuille.dump"))
    v = s.column("vx") - poiseuille_exact(s.column("y"), tend)
    return {"poiseuille": float(np.sqrt(np.mean(v * v)) / 0.125)}


SHOCK_LEFT = GasState(1.0, 0.0, 1.0)    # p = 0.4 rho e/m, e/m = 2.5
SHOCK_RIGHT = GasState(1.0, 0.0, 0.25)  # e/m = 0.625
SHOCK_WINDOW = 25.0


def shock_error(scratch: Path, p: Point, tend: float) -> dict:
    s = _last(rc.parse_dump(scratch / "shock.dump"))
    x = s.column("x")
    rho = s.column("c_rhoatom")
    inside = np.abs(x) < SHOCK_WINDOW
    x, rho = x[inside], rho[inside]
    exact = riemann_density(x, tend, SHOCK_LEFT, SHOCK_RIGHT)
    vol = 1.0 / rho  # m/rho, equal masses
    return {"shock": float(np.sum(np.abs(rho - exact) * vol) / np.sum(vol))}


RIGID_V0 = np.array([0.5, 0.0, 3.0])
RIGID_W0 = np.array([0.5, 0.0, 2.0])
RIGID_G = np.array([0.0, 0.0, -1.0])


def rigid_error(scratch: Path, p: Point, tend: float) -> dict:
    snaps = rc.parse_dump(scratch / "rigid.dump")
    s0, s1 = snaps[0], _last(snaps)
    cols = ["xu", "yu", "zu"]
    r0 = np.stack([s0.column(c) for c in cols], axis=1)
    r1 = np.stack([s1.column(c) for c in cols], axis=1)
    c0 = r0.mean(axis=0)  # equal masses
    c1 = r1.mean(axis=0)
    c_exact = c0 + RIGID_V0 * tend + 0.5 * RIGID_G * tend ** 2
    fall = float(np.linalg.norm(c1 - c_exact) / np.linalg.norm(c_exact - c0))
    b = r0 - c0
    inertia = sum(np.dot(q, q) * np.eye(3) - np.outer(q, q) for q in b)
    i1, i3 = inertia[0, 0], inertia[2, 2]
    if not (np.allclose(inertia, np.diag(np.diag(inertia))) and abs(inertia[1, 1] - i1) < 1e-12 * i1):
        raise ValueError("the rigid body is not a symmetric top about z at t = 0")
    ang = inertia @ RIGID_W0
    rot = rotation(ang, np.linalg.norm(ang) / i1 * tend) @ rotation(
        [0, 0, 1], (1.0 / i3 - 1.0 / i1) * ang[2] * tend)
    exact = b @ rot.T
    spin = float(np.max(np.linalg.norm((r1 - c1) - exact, axis=1)) / np.max(np.linalg.norm(b, axis=1)))
    return {"rigid fall": fall, "rigid spin": spin}


@dataclass
class Scene:
    name: str
    deck: str
    tend: float
    error: object          # (scratch, Point, tend) -> {scene label: error}
    points: list
    quick: list
    res_label: str         # what `res` counts
    extra: tuple = ()      # fixed extra arguments of every run


def _heat_points(res_list, fo_res, fo_list, fo=0.05):
    d = 1.0e-4
    pts = [Point(n, fo * (0.6 / n) ** 2 / d, "res") for n in res_list]
    pts += [Point(fo_res, f * (0.6 / fo_res) ** 2 / d, "dt") for f in fo_list]
    return pts


def _pois_points(res_list, dt_res, c_list, c=0.2):
    pts = [Point(n, c / n ** 2, "res") for n in res_list]
    pts += [Point(dt_res, k / dt_res ** 2, "dt") for k in c_list]
    return pts


def _shock_points(res_list, dt_res, c_list, c=0.05):
    pts = [Point(n, c / n, "res") for n in res_list]
    pts += [Point(dt_res, k / dt_res, "dt") for k in c_list]
    return pts


SCENES = [
    # heat: dt = Fo dx^2 / D with Fo = 0.05 over the resolutions (h = 2 dx);
    # Fo varied at res 240
    Scene("heat", "tests/decks/wp/heat.in", 4.0, heat_error,
          _heat_points([30, 60, 120, 240, 480], 240, [0.4, 0.2, 0.0125, 0.003]),
          _heat_points([30, 60, 120, 240], 120, []),
          "particles along the bar"),
    # the same with h = 3 dx (converges where h = 2 dx stalls)
    Scene("heat3", "tests/decks/wp/heat.in", 4.0, heat3_error,
          _heat_points([60, 120, 240, 480], 240, []),
          _heat_points([60, 120, 240], 240, []),
          "particles along the bar", ("-var", "hfac", "3.0")),
    # poiseuille: dt = 0.2 dx^2 / nu; dt varied at res 20
    Scene("poiseuille", "tests/decks/wp/poiseuille.in", 0.2, poiseuille_error,
          _pois_points([10, 20, 40, 80, 160], 20, [0.4, 0.1, 0.05]),
          _pois_points([10, 20, 30, 40], 20, []),
          "fluid rows across the channel"),
    # shock: dt = 0.05 dx (shock_2d.in's); dt varied at res 2
    Scene("shock", "tests/decks/wp/shock.in", 10.0, shock_error,
          _shock_points([1, 2, 4, 8, 16], 2, [0.4, 0.2, 0.1]),
          _shock_points([1, 2, 3, 4], 2, []),
          "particles per unit length"),
    # rigid: no resolution; dt only
    Scene("rigid", "tests/decks/wp/rigid.in", 20.0, rigid_error,
          [Point(None, dt, "dt") for dt in (0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001)],
          [Point(None, dt, "dt") for dt in (0.1, 0.05, 0.02, 0.01)],
          "-"),
]


# ------------------------------------------------------------------ running

def deck_args(p: Point) -> list:
    a = ["-var", "dt", repr(p.dt)]
    if p.res is not None:
        a = ["-var", "res", str(p.res)] + a
    return a


def count_atoms(log_path: Path):
    """Atoms and steps of the last `Loop time` line of a log."""
    try:
        for line in reversed(Path(log_path).read_text(errors="replace").split("\n")):
            if line.startswith("Loop time of"):
                t = line.split()
                return int(t[t.index("with") + 1]), int(t[t.index("for") + 1])
    except OSError:
        pass
    return None, None


def run_point(prog: str, scene: Scene, p: Point, repeats: int, keep: bool):
    """Run one point repeats times; return a result row dict (errors, times) or
    a row with an `error` message."""
    root = rc.repo_root()
    pre = []
    if prog in ("rlmp", "rlmp-mixed"):
        exe, env = rc.rlmp_exe(), {"RAYON_NUM_THREADS": "1"}
        if prog == "rlmp-mixed":
            pre = ["-sf", "mixed"]
    else:
        exe, env = rc.lmp_exe(), {"OMP_NUM_THREADS": "1"}
    best = None
    for _ in range(repeats):
        code, scratch, wall = rc.run_deck(exe, scene.deck, [],
                                          pre + deck_args(p) + list(scene.extra), root, env=env)
        if code != 0:
            tail = (scratch / "screen.txt").read_text(errors="replace").strip().split("\n")[-3:]
            return {"fail": f"rc {code}: {' / '.join(tail)}", "scratch": scratch}
        loop = rc.loop_time(scratch / "log.lammps")
        if best is None or wall < best["wall"]:
            if best is not None and not keep:
                shutil.rmtree(best["scratch"], ignore_errors=True)
            best = {"wall": wall, "loop": loop, "scratch": scratch}
        elif not keep:
            shutil.rmtree(scratch, ignore_errors=True)
    try:
        best["errors"] = scene.error(best["scratch"], p, scene.tend)
    except (ValueError, KeyError, OSError, IndexError) as e:
        best["fail"] = f"error measure: {e}"
    best["atoms"], best["steps"] = count_atoms(best["scratch"] / "log.lammps")
    if not keep:
        shutil.rmtree(best["scratch"], ignore_errors=True)
    return best


COLOURS = {"heat": "tab:red", "heat h=3dx": "tab:orange", "poiseuille": "tab:blue", "shock": "tab:green",
           "rigid fall": "tab:gray", "rigid spin": "tab:purple"}
MARKERS = {"rlmp": "o", "lammps": "s", "rlmp-mixed": "^"}
LINES = {"rlmp": "-", "lammps": "--", "rlmp-mixed": "-."}


def plot(rows, path: Path) -> bool:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        log("report_wp: matplotlib is missing, no plot")
        return False
    fig, axes = plt.subplots(1, 2, figsize=(12, 6), sharey=True)
    floor = 1e-16
    for ax, key, label in ((axes[0], "wall", "wall time of the process [s]"),
                           (axes[1], "loop", "loop time (LAMMPS's \"Loop time of\") [s]")):
        for label_scene in COLOURS:
            for prog in MARKERS:
                pts = [r for r in rows if r["scene"] == label_scene and r["program"] == prog
                       and r.get(key) is not None and r.get("error") is not None]
                if not pts:
                    continue
                style = LINES[prog]
                for series, fill in (("res", True), ("dt", False)):
                    # along the series: by resolution, or by decreasing dt
                    order = (lambda r: r["res"] or 0) if series == "res" else (lambda r: -r["dt"])
                    sp = sorted((r for r in pts if r["series"] == series), key=order)
                    if not sp:
                        continue
                    xs = [r[key] for r in sp]
                    ys = [max(r["error"], floor) for r in sp]
                    ax.plot(xs, ys, linestyle=style if series == "res" else ":",
                            marker=MARKERS[prog], color=COLOURS[label_scene],
                            markerfacecolor=COLOURS[label_scene] if fill else "none",
                            alpha=0.9, linewidth=1.2 if series == "res" else 0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("error against the exact solution")
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=c, marker="o", linestyle="-", label=s) for s, c in COLOURS.items()
               if any(r["scene"] == s for r in rows)]
    handles += [Line2D([], [], color="k", marker="o", linestyle="-", label="rlmp (1 thread)"),
                Line2D([], [], color="k", marker="s", linestyle="--", label="LAMMPS (1 rank)"),
                *([Line2D([], [], color="k", marker="^", linestyle="-.",
                          label="rlmp -sf mixed (1 thread)")]
                  if any(r["program"] == "rlmp-mixed" for r in rows) else []),
                Line2D([], [], color="k", marker="o", markerfacecolor="none", linestyle=":",
                       label="dt varied at one resolution (hollow)")]
    axes[1].legend(handles=handles, fontsize=8, loc="best")
    fig.suptitle("Work-precision: error against the exact solution vs time (tools/report_wp.py)")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return True


def _slope(pts, key, min_time=0.05):
    """Least-squares slope of log(error) against log(time) over a series, from
    the points that took at least min_time (shorter ones are start-up)."""
    pts = [r for r in pts if r.get(key) and r[key] >= min_time and r["error"] > 0]
    if len(pts) < 3:
        return None
    x = np.log([r[key] for r in pts])
    y = np.log([r["error"] for r in pts])
    return float(np.polyfit(x, y, 1)[0])


def verdict(rows) -> list:
    """One line per scene: the time ratio LAMMPS/rlmp over the points both ran
    (all, and those where LAMMPS's loop took >= 0.2 s, so that start-up does not
    dominate), how far their errors differ, the best error reached and the
    slope of log error against log wall time along the resolution series."""
    lines = []
    for scene in COLOURS:
        pairs = []
        for r in rows:
            if r["scene"] != scene or r["program"] != "rlmp" or r.get("error") is None:
                continue
            for q in rows:
                if (q["scene"] == scene and q["program"] == "lammps" and q["res"] == r["res"]
                        and q["dt"] == r["dt"] and q.get("error") is not None):
                    pairs.append((r, q))
        if not pairs:
            continue
        wall = [q["wall"] / r["wall"] for r, q in pairs]
        loop = [q["loop"] / r["loop"] for r, q in pairs if r.get("loop") and q.get("loop")]
        big = [q["loop"] / r["loop"] for r, q in pairs
               if r.get("loop") and q.get("loop") and q["loop"] >= 0.2]
        rel = [abs(r["error"] - q["error"]) / max(abs(q["error"]), 1e-300) for r, q in pairs]
        best_r, best_q = min(pairs, key=lambda rq: rq[0]["error"])
        s = (f"- **{scene}**: {len(pairs)} points; errors of the two programs differ by at most "
             f"{max(rel):.1e} (relative); LAMMPS/rlmp wall time {min(wall):.2g}-{max(wall):.2g}x "
             f"(median {float(np.median(wall)):.2g}x)")
        if loop:
            s += f", loop time median {float(np.median(loop)):.2g}x"
        if big:
            s += f" ({float(np.median(big)):.2g}x where LAMMPS's loop took >= 0.2 s, {len(big)} points)"
        s += (f"; best error {best_r['error']:.2e} (resolution {best_r['res'] if best_r['res'] is not None else '-'}"
              f", dt {best_r['dt']:.3g}) in {best_r['wall']:.2g} s (rlmp) / {best_q['wall']:.2g} s (LAMMPS)")
        if any(r["series"] == "res" for r, _ in pairs):
            k = _slope([r for r, _ in pairs if r["series"] == "res"], "wall")
            if k is not None:
                s += (f"; along the resolution series (runs >= 0.05 s) error ~ (rlmp wall "
                      f"time)^{k:.2f}, so 10x the time buys {10 ** (-k):.2g}x less error"
                      if k < -0.05 else
                      f"; along the resolution series (runs >= 0.05 s) more time buys no "
                      f"accuracy (slope {k:.2f})")
        else:  # dt only (rigid): the start-up dominates the time, give the order in dt
            pts = [r for r, _ in pairs if r["error"] > 0]
            if len(pts) >= 3:
                k = float(np.polyfit(np.log([r["dt"] for r in pts]),
                                     np.log([r["error"] for r in pts]), 1)[0])
                s += f"; error ~ dt^{k:.2f}"
        lines.append(s)
    return lines + mixed_verdict(rows)


def mixed_verdict(rows) -> list:
    """One line per scene with rlmp-mixed points: its error against rlmp's (the
    relative change, largest and median) and rlmp's loop time over its own."""
    lines = []
    for scene in COLOURS:
        pairs = [(r, q) for r in rows if r["scene"] == scene and r["program"] == "rlmp"
                 for q in rows if q["scene"] == scene and q["program"] == "rlmp-mixed"
                 and q["res"] == r["res"] and q["dt"] == r["dt"]
                 and r.get("error") is not None and q.get("error") is not None]
        if not pairs:
            continue
        rel = [abs(q["error"] - r["error"]) / max(abs(r["error"]), 1e-300) for r, q in pairs]
        loop = [r["loop"] / q["loop"] for r, q in pairs if r.get("loop") and q.get("loop")]
        s = (f"- **{scene}, -sf mixed**: {len(pairs)} points; error against the exact solution "
             f"changes by at most {max(rel):.1e} relative to rlmp's (median "
             f"{float(np.median(rel)):.1e})")
        if loop:
            s += (f"; rlmp/rlmp-mixed loop time {min(loop):.2g}-{max(loop):.2g}x (median "
                  f"{float(np.median(loop)):.2g}x)")
        lines.append(s)
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="report_wp.py", description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=None, help="output folder (default tools/results/wp)")
    ap.add_argument("--scenes", default=None,
                    help="comma-separated scenes (heat, heat3, poiseuille, shock, rigid; "
                         "default all)")
    ap.add_argument("--quick", action="store_true", help="fewer, smaller points (a smoke test)")
    ap.add_argument("-r", "--repeats", type=int, default=1, help="runs per point (fastest kept)")
    ap.add_argument("--no-lmp", action="store_true", help="rlmp only")
    ap.add_argument("--keep", action="store_true", help="keep the scratch directories")
    ap.add_argument("--mixed", action="store_true",
                    help="also run rlmp -sf mixed (a third program, rlmp-mixed)")
    args = ap.parse_args(argv)

    out = Path(args.out) if args.out else rc.repo_root() / "tools" / "results" / "wp"
    out.mkdir(parents=True, exist_ok=True)
    wanted = args.scenes.split(",") if args.scenes else [s.name for s in SCENES]
    unknown = [w for w in wanted if w not in [s.name for s in SCENES]]
    if unknown:
        log(f"report_wp: unknown scene(s) {unknown}")
        return 2
    progs = ["rlmp"] if args.no_lmp else ["rlmp", "lammps"]
    if args.mixed:
        progs.insert(1, "rlmp-mixed")
    if not rc.rlmp_exe().exists():
        log(f"report_wp: {rc.rlmp_exe()} missing (cargo build --release)")
        return 2
    if "lammps" in progs and not rc.lmp_exe().exists():
        log(f"report_wp: {rc.lmp_exe()} missing (set LMP=...)")
        return 2

    rows, failed = [], False
    for scene in SCENES:
        if scene.name not in wanted:
            continue
        for p in (scene.quick if args.quick else scene.points):
            for prog in progs:
                got = run_point(prog, scene, p, max(1, args.repeats), args.keep)
                if "fail" in got:
                    log(f"report_wp: {scene.name} {prog} res {p.res} dt {p.dt:.4g}: {got['fail']}")
                    failed = True
                    continue
                for label, err in got["errors"].items():
                    rows.append({"scene": label, "program": prog, "res": p.res, "dt": p.dt,
                                 "series": p.series, "steps": got["steps"], "atoms": got["atoms"],
                                 "wall": got["wall"], "loop": got["loop"], "error": err})
                log(f"  {scene.name:10s} {prog:6s} res {str(p.res):>4s} dt {p.dt:<10.4g} "
                    f"wall {got['wall']:8.3f} s loop {got['loop'] or 0:8.3f} s  "
                    + " ".join(f"{k} {v:.3e}" for k, v in got["errors"].items()))

    header = ["scene", "program", "resolution", "dt", "series", "steps", "atoms",
              "wall [s]", "loop [s]", "error"]
    table = [[r["scene"], r["program"], r["res"] if r["res"] is not None else "-", r["dt"],
              r["series"], r["steps"], r["atoms"], r["wall"], r["loop"], r["error"]] for r in rows]
    rc.write_table(out / "wp.csv", header, table)
    text = rc.write_table(out / "WP.md", header, table,
                          title="## Work-precision (tools/report_wp.py)")
    lines = verdict(rows)
    paired = []
    has_mixed = any(r["program"] == "rlmp-mixed" for r in rows)
    for r in rows:
        if r["program"] != "rlmp":
            continue
        same = lambda prog: next((q for q in rows if q["program"] == prog  # noqa: E731
                                  and q["scene"] == r["scene"] and q["res"] == r["res"]
                                  and q["dt"] == r["dt"]), None)
        q = same("lammps")
        if q is None:
            continue
        row = [r["scene"], r["res"] if r["res"] is not None else "-", r["dt"],
               r["steps"], r["atoms"], r["error"], q["error"], r["wall"], q["wall"],
               r["loop"], q["loop"], q["wall"] / r["wall"],
               q["loop"] / r["loop"] if r["loop"] and q["loop"] else None]
        if has_mixed:
            m = same("rlmp-mixed") or {}
            row += [m.get("error"), m.get("loop"),
                    q["loop"] / m["loop"] if m.get("loop") and q["loop"] else None]
        paired.append(row)
    if paired:
        cols = ["scene", "res", "dt", "steps", "atoms", "error rlmp", "error LAMMPS",
                "wall rlmp [s]", "wall LAMMPS [s]", "loop rlmp [s]",
                "loop LAMMPS [s]", "LAMMPS/rlmp wall", "LAMMPS/rlmp loop"]
        if has_mixed:
            cols += ["error rlmp-mixed", "loop rlmp-mixed [s]", "LAMMPS/rlmp-mixed loop"]
        side = rc.write_table(out / "wp_paired.md", cols, paired, title="### Side by side")
    with open(out / "WP.md", "a") as f:
        if paired:
            f.write("\n" + side)
        f.write("\nseries: `res` = resolution varied at a fixed dt rule, `dt` = dt varied at "
                "one resolution. wall = the whole process, loop = the log's \"Loop time of\". "
                "rlmp: RAYON_NUM_THREADS=1; LAMMPS: 1 process.\n\n")
        f.write("\n".join(lines) + "\n")
    print(text)
    print("\n".join(lines))
    if plot(rows, out / "wp.png"):
        log(f"report_wp: wrote {out}/WP.md, wp.csv and wp.png")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
