#!/usr/bin/env python3
"""rlmp against LAMMPS, deck by deck: the reports of issue 9.

Run with the repository's venv (numpy, matplotlib; tools/install_report_deps.sh):

    .venv/bin/python tools/report.py deviation [options] [deck ...]
    .venv/bin/python tools/report.py speed     [options] [deck ...]
    .venv/bin/python tools/report.py wp        [options]          (tools/report_wp.py)
    .venv/bin/python tools/report.py all       [options] [deck ...]

Decks are those of a manifest (default inputs/MANIFEST, the thesis decks' short
variants; `--manifest tests/decks/sph/MANIFEST` for the SPH test decks), named as in
its first column (inputs/dcm.in, sph/membrane_tube.in); no deck named: every deck
of the manifest whose status is 0.

deviation
    Runs each deck in rlmp, in the reference LAMMPS and in LAMMPS once more with
    a 30 % larger neighbour skin (`-var skin 1.3*X`, X from the deck's `variable
    skin index X`; a deck without one has its `neighbor` line scaled in the
    scratch copy, as tools/sph_envelope.sh does), each in a fresh scratch copy
    (report_common.run_deck). For every dump the deck writes (manifest `writes`,
    .txt files left out) and every snapshot: the simulated time (step x dt, dt from
    LAMMPS's log), rlmp's deviation from LAMMPS and LAMMPS's own envelope (LAMMPS
    with the larger skin against LAMMPS), with the metric of tests/common/sph.rs
    (report_common.dump_deviation), the largest over atoms and over the columns of
    each quantity:
        x    positions x y z (xu yu zu) / box length
        v    velocities vx vy vz / largest |v| of the snapshot
        rho  SPH density (c_ID of compute sph/rho/atom, rho of compute property/atom,
             or a column named *rho*, not drho): relative, floor 1e-3 of the column max
        e    SPH internal energy (compute sph/e/atom, esph of property/atom, c_e...)
        other  every other float column (forces, drho, T, ...), shown, not judged
    Writes to --out (default tools/results/deviation/): <deck>.md and <deck>.csv
    (one table per dump: frame, step, time, rlmp x/v/rho/e/other, envelope
    x/v/rho/e/other, and the wall time of the three runs), <deck>.png (log-scale
    deviation against simulated time: solid rlmp-LAMMPS, dashed the LAMMPS
    envelope, one colour per quantity), SUMMARY.md, summary.csv and summary.png.
    Verdict per deck: "inside the envelope" when, for each of x, v, rho, e, rlmp's
    largest deviation is at most max(largest envelope, --floor); else
    "outside: ..." naming the quantities (and whether they are still within the
    SPH tests' trajectory bar 1e-9).

speed
    Runs each deck with rlmp on P threads (RAYON_NUM_THREADS=P) and LAMMPS on P
    MPI ranks (P=1: lmp directly; P>1: `mpirun -np P lmp`, the mpirun next to
    lmp), for P in --widths (default 1,2), -r times, interleaved (repeat by
    repeat, deck by deck, width by width: rlmp, lmp), the way tools/bench_sph.sh
    does for its benchmark deck. Measures the loop time (sum of the log's "Loop
    time of" lines over all runs) and the wall time around the process, keeps the
    best (--stat best, default) or the median. Writes --out (default
    tools/results/speed/) SPEED.md and speed.csv: per deck and P, both times of
    both programs and the speed-up LAMMPS time / rlmp time (> 1: rlmp faster).

wp
    The work-precision report (error against exact solutions vs wall time):
    tools/report_wp.py's main(argv), with the arguments after `wp`.

all
    deviation, speed (with the same manifest/deck options, and -r) and wp (with
    no arguments) in turn; exit status 1 if any of them failed.

Exit status: 0 all ran (verdicts are in the tables, not in the status); 1 a deck
failed to run or its outputs could not be compared, or bad usage.
"""

from __future__ import annotations

import argparse
import math
import re
import statistics
import sys
import tempfile
import shutil
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import report_common as rc  # noqa: E402

QUANTITIES = ("x", "v", "rho", "e", "other")
JUDGED = ("x", "v", "rho", "e")
COLOURS = {"x": "tab:blue", "v": "tab:orange", "rho": "tab:green", "e": "tab:red",
           "other": "tab:gray"}
# The SPH tests' bar on trajectories (tests/common/sph.rs TOL_TRAJ).
TOL_TRAJ = 1e-9
# Zero deviations are drawn at this value on the log-scale plots.
PLOT_ZERO = 1e-17


def log(msg):
    print(msg, file=sys.stderr, flush=True)


# ------------------------------------------------------------------ decks

def add_deck_options(p):
    p.add_argument("decks", nargs="*", metavar="deck",
                   help="decks as named in the manifest (default: all with status 0)")
    p.add_argument("--manifest", default="inputs/MANIFEST",
                   help="manifest file (default inputs/MANIFEST; relative paths from the repo root)")
    p.add_argument("--base", default=None,
                   help="folder the manifest's paths are relative to "
                        "(default: repo root for inputs/MANIFEST, tests/decks for tests/decks/...)")
    p.add_argument("--timeout", type=float, default=900.0, help="seconds per run (default 900)")
    p.add_argument("--keep", action="store_true", help="keep the scratch directories (paths printed)")


def select_decks(args):
    root = rc.repo_root()
    man = Path(args.manifest)
    if not man.is_absolute():
        man = root / man
    if not man.exists():
        raise SystemExit(f"report.py: no manifest {man}")
    decks = rc.read_manifest(man, args.base)
    if args.decks:
        by_name = {d.deck: d for d in decks}
        missing = [n for n in args.decks if n not in by_name]
        if missing:
            raise SystemExit(f"report.py: not in {man}: {', '.join(missing)}")
        decks = [by_name[n] for n in args.decks]
    else:
        decks = [d for d in decks if d.status == 0]
    if not decks:
        log(f"report.py: {man} lists no deck (with status 0)")
    return decks


def deck_label(deck):
    """A file-name-safe label of a deck path: inputs/dcm.in -> inputs_dcm."""
    s = re.sub(r"\.in$", "", deck)
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", s)


def check_executables(need_mpi=False):
    problems = []
    if not rc.rlmp_exe().exists():
        problems.append(f"no rlmp at {rc.rlmp_exe()} (cargo build --release, or set RLMP)")
    if not rc.lmp_exe().exists():
        problems.append(f"no LAMMPS at {rc.lmp_exe()} (tools/install_lammps.sh, or set LMP)")
    if need_mpi and not rc.mpirun_exe().exists():
        problems.append(f"no mpirun at {rc.mpirun_exe()} (set MPIRUN)")
    if problems:
        raise SystemExit("report.py: " + "; ".join(problems))


def scaled_skin_deck(src, factor, dest_dir):
    """A copy of deck src in dest_dir with its `neighbor SKIN ...` line scaled by factor
    (as tools/sph_envelope.sh does for decks without `variable skin index`)."""
    out = []
    hit = False
    for line in Path(src).read_text().split("\n"):
        m = re.match(r"^(\s*neighbor\s+)(\S+)(\s.*)?$", line)
        if m:
            skin = re.sub(r"\$\{(\w+)\}", r"v_\1", m.group(2))
            line = f"{m.group(1)}$({factor}*({skin})){m.group(3) or ''}"
            hit = True
        out.append(line)
    if not hit:
        return None
    dest = Path(dest_dir) / Path(src).name
    dest.write_text("\n".join(out))
    return dest


# ------------------------------------------------------------------ deviation

_COMPUTE = re.compile(r"^\s*compute\s+(\S+)\s+\S+\s+(\S+)(.*)$")


def column_classes(deck_file, cols):
    """{dump column: quantity (x v rho e other)} for the float columns of a dump.

    c_ID / c_ID[k] columns are resolved through the deck's compute lines
    (sph/rho/atom -> rho, sph/e/atom -> e, property/atom's k-th attribute rho /
    esph); anything else by name.
    """
    computes = {}
    try:
        for line in Path(deck_file).read_text().split("\n"):
            m = _COMPUTE.match(line.split("#")[0])
            if m:
                computes[m.group(1)] = (m.group(2), m.group(3).split())
    except OSError:
        pass
    out = {}
    for c in cols:
        if c in rc.INT_COLUMNS:
            continue
        q = "other"
        if c in ("x", "y", "z", "xu", "yu", "zu"):
            q = "x"
        elif c in ("vx", "vy", "vz"):
            q = "v"
        else:
            m = re.match(r"^c_([^\[\]]+)(?:\[(\d+)\])?$", c)
            attr = None
            if m and m.group(1) in computes:
                style, cargs = computes[m.group(1)]
                if style == "sph/rho/atom":
                    attr = "rho"
                elif style == "sph/e/atom":
                    attr = "esph"
                elif style == "property/atom":
                    k = int(m.group(2)) - 1 if m.group(2) else 0
                    attr = cargs[k] if 0 <= k < len(cargs) else None
                else:
                    attr = ""   # another compute: judged by nothing below
            name = attr if attr is not None else c
            if name == "rho" or (attr is None and re.search(r"(^|_)rho", name) and "drho" not in name):
                q = "rho"
            elif name == "esph" or (attr is None and re.match(r"^(c_|v_|f_)?(e|esph|eatom|e_peratom|ie_atom|e_atom)$", name)):
                q = "e"
        out[c] = q
    return out


def group_max(devs, classes):
    """{quantity: largest deviation of its columns} (None when the dump has none)."""
    out = {q: None for q in QUANTITIES}
    for c, d in devs.items():
        q = classes.get(c)
        if q is None:
            continue
        out[q] = d if out[q] is None else max(out[q], d)
    return out


def compare_dumps(ref_path, got_path, classes):
    """[(step, {quantity: dev})] of got against ref, snapshot by snapshot; raises
    ValueError on a structural mismatch (snapshot count, steps, columns, ids)."""
    ref = rc.parse_dump(ref_path)
    got = rc.parse_dump(got_path)
    if len(ref) != len(got):
        raise ValueError(f"{Path(got_path).name}: {len(got)} snapshots, LAMMPS wrote {len(ref)}")
    colmax = rc.column_max(ref)
    return [(a.step, group_max(rc.dump_deviation(a, b, colmax), classes)) for a, b in zip(ref, got)]


def run_three(d, args, work):
    """Run rlmp, LAMMPS and LAMMPS with the larger skin; {tag: (rc, dir, wall)}."""
    src = d.base / d.deck
    skin = rc.deck_skin(src)
    runs = {}
    env_r = {"RAYON_NUM_THREADS": str(args.threads), "OMP_NUM_THREADS": str(args.threads)}
    env_l = {"OMP_NUM_THREADS": "1"}
    runs["rlmp"] = rc.run_deck(rc.rlmp_exe(), d.deck, d.needs, d.args, d.base, env=env_r,
                               scratch=work / "rlmp", timeout=args.timeout)
    runs["lmp"] = rc.run_deck(rc.lmp_exe(), d.deck, d.needs, d.args, d.base, env=env_l,
                              scratch=work / "lmp", timeout=args.timeout)
    if skin is not None:
        extra = ["-var", "skin", repr(args.skin_factor * skin)]
        runs["env"] = rc.run_deck(rc.lmp_exe(), d.deck, d.needs, list(d.args) + extra, d.base,
                                  env=env_l, scratch=work / "env", timeout=args.timeout)
    else:
        tmp = work / "deck_scaled"
        tmp.mkdir(parents=True, exist_ok=True)
        scaled = scaled_skin_deck(src, args.skin_factor, tmp)
        if scaled is None:
            raise ValueError("neither `variable skin index` nor a neighbor line")
        runs["env"] = rc.run_deck(rc.lmp_exe(), scaled, d.needs, d.args, d.base, env=env_l,
                                  scratch=work / "env", timeout=args.timeout)
    return runs, skin


def fmt(v):
    if v is None:
        return "-"
    if v == 0:
        return "0"
    if math.isinf(v):
        return "inf"
    return f"{v:.2e}"


def verdict(rmax, emax, floor):
    """'inside the envelope' or 'outside: ...' from the largest deviations per quantity.

    Inside: rlmp's largest deviation of each of x, v, rho, e is at most the envelope's;
    one above the envelope but at most `floor` (round-off) is named in brackets;
    one above both makes the verdict "outside: ...".
    """
    bad, roundoff, zero_env = [], [], []
    for q in JUDGED:
        r, e = rmax.get(q), emax.get(q)
        if r is None:
            continue
        e = e or 0.0
        if r <= e:
            continue
        if e == 0.0:
            zero_env.append(q)
        if r <= floor:
            roundoff.append(q)
        else:
            bad.append(f"{q} {fmt(r)} > envelope {fmt(e)}")
    if not bad:
        if roundoff:
            return (f"inside the envelope (round-off above it, < {floor:.0e}: "
                    + ", ".join(roundoff) + ")")
        return "inside the envelope"
    worst = max(rmax.get(q) or 0.0 for q in JUDGED)
    tail = (f"; all within the SPH tests' bar {TOL_TRAJ:.0e}" if worst <= TOL_TRAJ
            else f"; above the SPH tests' bar {TOL_TRAJ:.0e}")
    if zero_env:
        tail += f" (envelope 0 for {', '.join(zero_env)}: skin x1.3 left LAMMPS bit for bit)"
    return "outside: " + ", ".join(bad) + tail


def plot_zero(values):
    """The value zeros are drawn at: PLOT_ZERO, or lower, below the smallest positive value."""
    pos = [v for v in values if v is not None and v > 0 and not math.isinf(v)]
    return min([PLOT_ZERO] + [10 ** math.floor(math.log10(min(pos)) - 1)] if pos else [PLOT_ZERO])


def plot_deck(path, label, series):
    """series: [(dump, times, rlmp {q: [..]}, env {q: [..]})] -> PNG at path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    n = len(series)
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 3.6 * n), squeeze=False)
    for ax, (dump, times, rdev, edev) in zip(axes[:, 0], series):
        zero = plot_zero([v for q in QUANTITIES for v in rdev[q] + edev[q]])
        handles = []
        for q in QUANTITIES:
            if all(v is None for v in rdev[q]):
                continue
            r = [max(v, zero) if v is not None else math.nan for v in rdev[q]]
            e = [max(v, zero) if v is not None else math.nan for v in edev[q]]
            ax.plot(times, r, "-o", color=COLOURS[q], ms=3, lw=1.4)
            ax.plot(times, e, "--", color=COLOURS[q], lw=1.0, alpha=0.8)
            handles.append(Line2D([], [], color=COLOURS[q], lw=3, label=q))
        handles += [Line2D([], [], color="black", ls="-", marker="o", ms=3, label="rlmp vs LAMMPS"),
                    Line2D([], [], color="black", ls="--", label="LAMMPS vs LAMMPS skin x1.3")]
        ax.set_yscale("log")
        ax.set_ylim(bottom=zero / 2)
        ax.set_xlabel("simulated time (step x dt, or thermo Time)")
        ax.set_ylabel("deviation (tests/common/sph.rs)")
        ax.set_title(f"{label}: {dump}  (0 drawn at {zero:.0e})", fontsize=9)
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(handles=handles, fontsize=7, ncol=2, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_summary(path, rows):
    """rows: [(label, rmax {q}, emax {q})] -> grouped log-scale bars."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = len(rows)
    fig, ax = plt.subplots(figsize=(max(8.5, 1.4 * n + 2), 4.6))
    width = 0.8 / len(JUDGED)
    for k, q in enumerate(JUDGED):
        xs = [i + (k - (len(JUDGED) - 1) / 2) * width for i in range(n)]
        r = [max(row[1].get(q) or 0.0, PLOT_ZERO) if row[1].get(q) is not None else 0 for row in rows]
        e = [max(row[2].get(q) or 0.0, PLOT_ZERO) if row[2].get(q) is not None else 0 for row in rows]
        ax.bar(xs, r, width * 0.9, color=COLOURS[q], label=f"{q}: rlmp max")
        ax.scatter(xs, [v if v else math.nan for v in e], marker="_", s=300, color="black",
                   zorder=3, label="LAMMPS envelope max" if k == 0 else None)
    ax.set_yscale("log")
    ax.set_ylim(bottom=PLOT_ZERO / 2)
    ax.set_xticks(range(n))
    ax.set_xticklabels([row[0] for row in rows], rotation=20, ha="right", fontsize=8)
    ax.set_ylabel("largest deviation over the run")
    ax.set_title("rlmp vs LAMMPS (bars) and LAMMPS vs LAMMPS skin x1.3 (black marks)",
                 fontsize=9, pad=40)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=3, loc="lower center", bbox_to_anchor=(0.5, 1.02), frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def cmd_deviation(argv):
    p = argparse.ArgumentParser(prog="report.py deviation",
                                description="rlmp's deviation from LAMMPS along each run, "
                                            "with LAMMPS's own envelope (skin x1.3)")
    add_deck_options(p)
    p.add_argument("--out", default="tools/results/deviation", help="results directory")
    p.add_argument("--skin-factor", type=float, default=1.3, help="envelope skin factor (1.3)")
    p.add_argument("--floor", type=float, default=1e-12,
                   help="deviations up to this count as inside an envelope of 0 (1e-12)")
    p.add_argument("--threads", type=int, default=1, help="rlmp threads (RAYON_NUM_THREADS, 1)")
    p.add_argument("--no-plots", action="store_true", help="tables only")
    args = p.parse_args(argv)
    check_executables()
    decks = select_decks(args)
    out = Path(args.out)
    if not out.is_absolute():
        out = rc.repo_root() / out
    out.mkdir(parents=True, exist_ok=True)
    summary, csv_summary = [], []
    plot_rows = []
    failed = 0
    for d in decks:
        label = deck_label(d.deck)
        log(f"== deviation {d.deck}")
        work = Path(tempfile.mkdtemp(prefix=f"rlmp-report-dev.{label}."))
        try:
            res = deviation_deck(d, args, work, out, label)
        except Exception as exc:  # a deck that cannot be compared: say so, go on
            res = None
            log(f"   FAILED: {exc}")
            summary.append([d.deck, "-", "-", "-", "-", "-", "-", "-", f"not compared: {exc}"])
            csv_summary.append([d.deck] + [None] * (2 + 3 * len(JUDGED) + 2) + [f"not compared: {exc}"])
            failed = 1
        if res is not None:
            summary.append(res["row"])
            csv_summary.append(res["csv"])
            plot_rows.append((label, res["rmax"], res["emax"]))
            log(f"   {res['row'][-1]}")
        if args.keep:
            log(f"   scratch kept: {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    header = ["deck", "frames", "final rlmp x, v, rho, e", "max rlmp x, v, rho, e",
              "max envelope x, v, rho, e", "wall rlmp s", "wall LAMMPS s", "wall LAMMPS x1.3 s",
              "verdict"]
    text = rc.write_table(out / "SUMMARY.md", header, summary,
                          title="## rlmp against LAMMPS: deviation along the run "
                                "(tools/report.py deviation)")
    with open(out / "SUMMARY.md", "a") as f:
        f.write(f"\nManifest {args.manifest}; envelope: LAMMPS against LAMMPS with the neighbour "
                f"skin x{args.skin_factor}; metric of tests/common/sph.rs; verdict: rlmp's largest "
                f"deviation of each of x, v, rho, e at most max(largest envelope, {args.floor:.0e}). "
                f"rlmp on {args.threads} thread(s), LAMMPS on 1 rank.\n")
    csv_header = (["deck", "frames"] + [f"final rlmp {q}" for q in JUDGED]
                  + [f"max rlmp {q}" for q in JUDGED] + [f"max envelope {q}" for q in JUDGED]
                  + ["wall rlmp s", "wall LAMMPS s", "wall LAMMPS x1.3 s", "verdict"])
    rc.write_table(out / "summary.csv", csv_header, csv_summary)
    if plot_rows and not args.no_plots:
        plot_summary(out / "summary.png", plot_rows)
    print(text)
    plots = plot_rows and not args.no_plots
    log(f"wrote {out}/SUMMARY.md, summary.csv" + (", summary.png" if plots else "")
        + (f" and one .md/.csv{'/.png' if plots else ''} per deck" if plot_rows else ""))
    return failed


def deviation_deck(d, args, work, out, label):
    runs, skin = run_three(d, args, work)
    for tag, (code, sdir, _) in runs.items():
        if code != d.status:
            tail = (sdir / "screen.txt").read_text(errors="replace").strip().split("\n")[-3:]
            raise ValueError(f"{tag} exit status {code}, manifest says {d.status}: " + "; ".join(tail))
    lmp_dir, rlmp_dir, env_dir = runs["lmp"][1], runs["rlmp"][1], runs["env"][1]
    segs = rc.timestep_segments(lmp_dir / "log.lammps")
    # the thermo Time column where it is printed at a dump's step (exact under
    # fix dt/reset), else step x dt
    thermo_t = rc.thermo_times(lmp_dir / "log.lammps")
    # the text dumps among the deck's outputs (.txt files, data, restart and other
    # files hold no ITEM: TIMESTEP snapshot and are left out)
    dumps = []
    for f in d.writes:
        if f.endswith(".txt") or not (lmp_dir / f).is_file():
            continue
        try:
            if rc.parse_dump(lmp_dir / f):
                dumps.append(f)
        except (ValueError, UnicodeDecodeError, IndexError):
            continue
    if not dumps:
        raise ValueError("writes no dump to compare")
    md = [f"## {d.deck}: rlmp against LAMMPS, and LAMMPS's envelope (skin x{args.skin_factor})", ""]
    md.append(f"Args: `{' '.join(d.args) or '-'}`; skin {skin if skin is not None else '(neighbor line)'}; "
              f"wall time rlmp {runs['rlmp'][2]:.2f} s, LAMMPS {runs['lmp'][2]:.2f} s, "
              f"LAMMPS skin x{args.skin_factor} {runs['env'][2]:.2f} s.")
    md.append("")
    csv_rows = []
    series = []
    rmax = {q: None for q in QUANTITIES}
    emax = {q: None for q in QUANTITIES}
    final = {q: None for q in QUANTITIES}
    nframes = 0
    header = ["frame", "step", "time"] + [f"rlmp {q}" for q in QUANTITIES] + \
             [f"env {q}" for q in QUANTITIES]
    for f in dumps:
        first = rc.parse_dump(lmp_dir / f)
        classes = column_classes(d.base / d.deck, first[0].cols if first else [])
        r = compare_dumps(lmp_dir / f, rlmp_dir / f, classes)
        e = compare_dumps(lmp_dir / f, env_dir / f, classes)
        rows = []
        times = []
        for k, ((step, rq), (_, eq)) in enumerate(zip(r, e)):
            t = thermo_t[step] if step in thermo_t else rc.sim_time(segs, step)
            times.append(t)
            rows.append([k, step, t] + [rq[q] for q in QUANTITIES] + [eq[q] for q in QUANTITIES])
            csv_rows.append([f, k, step, t] + [rq[q] for q in QUANTITIES] + [eq[q] for q in QUANTITIES])
            for q in QUANTITIES:
                if rq[q] is not None:
                    rmax[q] = rq[q] if rmax[q] is None else max(rmax[q], rq[q])
                if eq[q] is not None:
                    emax[q] = eq[q] if emax[q] is None else max(emax[q], eq[q])
        if r:
            # the final frame of the dump with the most frames stands for the deck
            if len(r) >= nframes:
                final = dict(r[-1][1])
            nframes = max(nframes, len(r))
        cls = ", ".join(f"{q}: {' '.join(c for c, v in classes.items() if v == q)}"
                        for q in QUANTITIES if any(v == q for v in classes.values()))
        md += [f"### {f} ({len(r)} frames; columns {cls})", ""]
        md.append("| " + " | ".join(header) + " |")
        md.append("|" + "|".join("---" for _ in header) + "|")
        for row in rows:
            md.append("| " + " | ".join([str(row[0]), str(row[1]), f"{row[2]:.6g}"] +
                                        [fmt(v) for v in row[3:]]) + " |")
        md.append("")
        series.append((f, times,
                       {q: [row[3 + i] for row in rows] for i, q in enumerate(QUANTITIES)},
                       {q: [row[3 + len(QUANTITIES) + i] for row in rows] for i, q in enumerate(QUANTITIES)}))
    v = verdict(rmax, emax, args.floor)
    md += [f"Verdict: {v}.", ""]
    (out / f"{label}.md").write_text("\n".join(md))
    rc.write_table(out / f"{label}.csv", ["dump"] + header, csv_rows)
    if not args.no_plots:
        # single-frame dumps (a final snapshot) are in the table; the plot shows the
        # trajectories, unless there are none
        multi = [x for x in series if len(x[1]) > 1]
        plot_deck(out / f"{label}.png", d.deck, multi or series)
    join = lambda m: ", ".join(fmt(m[q]) for q in JUDGED)
    row = [d.deck, nframes, join(final), join(rmax), join(emax),
           round(runs["rlmp"][2], 3), round(runs["lmp"][2], 3), round(runs["env"][2], 3), v]
    csv = ([d.deck, nframes] + [final[q] for q in JUDGED] + [rmax[q] for q in JUDGED]
           + [emax[q] for q in JUDGED] + [runs["rlmp"][2], runs["lmp"][2], runs["env"][2], v])
    return {"row": row, "csv": csv, "rmax": rmax, "emax": emax}


# ------------------------------------------------------------------ speed

def cmd_speed(argv):
    p = argparse.ArgumentParser(prog="report.py speed",
                                description="rlmp/LAMMPS speed: P threads against P MPI ranks")
    add_deck_options(p)
    p.add_argument("-r", "--repeats", type=int, default=3, help="repetitions (3)")
    p.add_argument("--stat", choices=("best", "median"), default="best",
                   help="statistic over the repetitions (best)")
    p.add_argument("--widths", default="1,2", help="P values: rlmp threads = LAMMPS ranks (1,2)")
    p.add_argument("--out", default="tools/results/speed", help="results directory")
    args = p.parse_args(argv)
    if args.repeats < 1:
        raise SystemExit("report.py speed: -r must be at least 1")
    widths = [int(w) for w in args.widths.split(",") if w.strip()]
    if not widths or min(widths) < 1:
        raise SystemExit("report.py speed: --widths must be positive integers")
    check_executables(need_mpi=any(w > 1 for w in widths))
    decks = select_decks(args)
    out = Path(args.out)
    if not out.is_absolute():
        out = rc.repo_root() / out
    out.mkdir(parents=True, exist_ok=True)
    # samples[(deck, P, engine)] = [(loop, wall), ...]
    samples = {}
    failed = {}
    work = Path(tempfile.mkdtemp(prefix="rlmp-report-speed."))
    try:
        for rep in range(1, args.repeats + 1):
            for d in decks:
                for w in widths:
                    for engine in ("rlmp", "lmp"):
                        key = (d.deck, w, engine)
                        if key in failed:
                            continue
                        log(f"   run {rep}/{args.repeats}: {engine} P={w} {d.deck}")
                        if engine == "rlmp":
                            res = rc.run_deck(rc.rlmp_exe(), d.deck, d.needs, d.args, d.base,
                                              env={"RAYON_NUM_THREADS": w, "OMP_NUM_THREADS": w},
                                              timeout=args.timeout, scratch=work / f"{deck_label(d.deck)}-{engine}-{w}-{rep}")
                        else:
                            res = rc.run_deck(rc.lmp_exe(), d.deck, d.needs, d.args, d.base,
                                              env={"OMP_NUM_THREADS": 1}, mpi=(w if w > 1 else None),
                                              timeout=args.timeout, scratch=work / f"{deck_label(d.deck)}-{engine}-{w}-{rep}")
                        code, sdir, wall = res
                        lt = rc.loop_time(sdir / "log.lammps")
                        if code != d.status or lt is None:
                            tail = (sdir / "screen.txt").read_text(errors="replace").strip().split("\n")[-2:]
                            failed[key] = f"exit status {code}" + ("" if lt is not None else ", no Loop time") \
                                + ": " + "; ".join(tail)
                            log(f"   ... FAILED: {failed[key]}")
                        else:
                            samples.setdefault(key, []).append((lt, wall))
                        if not args.keep:
                            shutil.rmtree(sdir, ignore_errors=True)
    finally:
        if args.keep:
            log(f"scratch kept: {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)

    def stat(vals):
        return min(vals) if args.stat == "best" else statistics.median(vals)

    def spread(vals):
        b = min(vals)
        return (max(vals) - b) / b if b > 0 else 0.0

    header = ["deck", "P", "rlmp loop s", "LAMMPS loop s", "speed-up loop",
              "rlmp wall s", "LAMMPS wall s", "speed-up wall", "spread rlmp/LAMMPS loop", "note"]
    rows = []
    for d in decks:
        for w in widths:
            r = samples.get((d.deck, w, "rlmp"), [])
            l = samples.get((d.deck, w, "lmp"), [])
            note = "; ".join(f"{e} failed: {failed[(d.deck, w, e)]}" for e in ("rlmp", "lmp")
                             if (d.deck, w, e) in failed)
            rl = stat([s[0] for s in r]) if r else None
            rw = stat([s[1] for s in r]) if r else None
            ll = stat([s[0] for s in l]) if l else None
            lw = stat([s[1] for s in l]) if l else None
            sp = " / ".join(f"{100 * spread([s[0] for s in x]):.0f}%" if x else "-" for x in (r, l))
            rows.append([d.deck, w, rl, ll, ll / rl if r and l and rl > 0 else None, rw, lw,
                         lw / rw if r and l and rw > 0 else None, sp, note or "-"])
    title = (f"## Speed: rlmp on P threads against LAMMPS on P MPI ranks "
             f"(tools/report.py speed, {args.stat} of {args.repeats}, interleaved)")
    text = rc.write_table(out / "SPEED.md", header, rows, title=title)
    with open(out / "SPEED.md", "a") as f:
        f.write("\nspeed-up = LAMMPS time / rlmp time (> 1: rlmp is faster); loop = sum of the "
                "log's \"Loop time of\" lines over all runs; wall = the whole process (start-up, "
                "setup and output included); spread = (worst - best) / best of the loop times. "
                "P = 1: lmp directly; P > 1: `mpirun -np P lmp`; rlmp: RAYON_NUM_THREADS=P.\n")
    rc.write_table(out / "speed.csv", header, rows)
    print(text)
    log(f"wrote {out}/SPEED.md and speed.csv")
    return 1 if failed else 0


# ------------------------------------------------------------------ wp, all

def cmd_wp(argv):
    path = Path(__file__).resolve().parent / "report_wp.py"
    if not path.exists():
        log(f"report.py wp: {path} is missing (the work-precision report is not installed)")
        return 1
    import importlib.util
    spec = importlib.util.spec_from_file_location("report_wp", path)
    mod = importlib.util.module_from_spec(spec)
    # registered before it runs, as a normal import would be (dataclasses look their
    # module up in sys.modules)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    if not hasattr(mod, "main"):
        log(f"report.py wp: {path} has no main(argv)")
        return 1
    res = mod.main(list(argv))
    return int(res or 0)


def cmd_all(argv):
    p = argparse.ArgumentParser(prog="report.py all",
                                description="deviation, speed and wp in turn")
    p.add_argument("decks", nargs="*", metavar="deck")
    p.add_argument("--manifest", default=None)
    p.add_argument("--base", default=None)
    p.add_argument("-r", "--repeats", default=None)
    p.add_argument("--out", default=None,
                   help="results root: OUT/deviation, OUT/speed (default tools/results/...)")
    args = p.parse_args(argv)
    common = []
    if args.manifest:
        common += ["--manifest", args.manifest]
    if args.base:
        common += ["--base", args.base]
    status = 0
    log("==== report.py deviation")
    dev_out = ["--out", str(Path(args.out) / "deviation")] if args.out else []
    speed_out = ["--out", str(Path(args.out) / "speed")] if args.out else []
    status |= cmd_deviation(common + dev_out + args.decks)
    log("==== report.py speed")
    status |= cmd_speed(common + speed_out + (["-r", args.repeats] if args.repeats else [])
                        + args.decks)
    log("==== report.py wp")
    status |= cmd_wp([])
    return 1 if status else 0


COMMANDS = {"deviation": cmd_deviation, "speed": cmd_speed, "wp": cmd_wp, "all": cmd_all}


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 1
    cmd = COMMANDS.get(argv[0])
    if cmd is None:
        log(f"report.py: unknown subcommand {argv[0]!r} (deviation, speed, wp, all)")
        return 1
    return cmd(argv[1:])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
