"""Shared helpers of the report tools (tools/report.py, tools/report_wp.py).

Issue 9's reports run a deck in rlmp and in the reference LAMMPS side by side; this
module holds what they share, so that every report runs decks, times them and reads
their outputs the same way:

    repo_root()                      the repository root (the folder above tools/)
    rlmp_exe()                       target/release/rlmp ($RLMP overrides)
    lmp_exe()                        .venv/bin/lmp, the reference LAMMPS ($LMP overrides)
    mpirun_exe()                     mpirun next to lmp ($MPIRUN overrides)
    run_deck(exe, deck_path, needs, args, base_dir, env=None, mpi=None,
             scratch=None, timeout=None, keep=True)
                                     -> (rc, scratch_dir, wall_seconds)
    parse_dump(path)                 -> [Snapshot] (LAMMPS text dump)
    loop_time(log_path)              -> sum of the "Loop time of X" lines (None if none)
    loop_times(log_path)             -> [X, ...] one per run
    timestep_segments(log_path)      -> [(first step, dt), ...] of the runs (sim. time)
    sim_time(segments, step)         -> simulated time at a step
    thermo_times(log_path)           -> {step: time} of thermo rows with a Time column
    dump_deviation(ref, got, colmax) -> {column: deviation} of one snapshot pair
    column_max(snapshots)            -> {column: largest |value| over all snapshots}
    read_manifest(path, base=None)   -> [ManifestDeck] (tests/decks/MANIFEST format)
    write_table(path, header, rows, title=None)
                                     markdown table (CSV when path ends in .csv)

A deck is run as tools/make_reference.sh and tools/sph_envelope.sh run it: the deck
(a path relative to base_dir) is copied into a fresh scratch directory under its base
name, each of its `needs` (paths relative to base_dir) to the same relative path
there, and the program runs in that directory as `exe -in <deck base name> args...`,
screen output into screen.txt. For the thesis decks of inputs/MANIFEST, base_dir is
the repository root (their `needs` are inputs/data/..., read from the scratch copy's
inputs/data/...); for tests/decks/MANIFEST and tests/decks/sph/MANIFEST it is
tests/decks.

Python 3 standard library plus numpy (parse_dump returns numpy arrays).
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = [
    "repo_root", "rlmp_exe", "lmp_exe", "mpirun_exe", "run_deck", "parse_dump",
    "Snapshot", "loop_time", "loop_times", "timestep_segments", "sim_time", "thermo_times",
    "dump_deviation", "column_max", "read_manifest", "ManifestDeck",
    "manifest_base", "write_table", "deck_skin", "INT_COLUMNS",
]


def repo_root() -> Path:
    """The repository root: the folder above tools/ (this file's folder)."""
    return Path(__file__).resolve().parent.parent


def rlmp_exe() -> Path:
    """rlmp: $RLMP, else $CARGO_TARGET_DIR/release/rlmp, else target/release/rlmp."""
    if os.environ.get("RLMP"):
        return Path(os.environ["RLMP"]).resolve()
    target = os.environ.get("CARGO_TARGET_DIR")
    base = Path(target) if target else repo_root() / "target"
    if not base.is_absolute():
        base = repo_root() / base
    return base / "release" / "rlmp"


def lmp_exe() -> Path:
    """The reference LAMMPS (22 Jul 2025): $LMP, else <repo>/.venv/bin/lmp."""
    if os.environ.get("LMP"):
        return Path(os.environ["LMP"]).absolute()
    return repo_root() / ".venv" / "bin" / "lmp"


def mpirun_exe() -> Path:
    """mpirun: $MPIRUN, else the mpirun next to lmp_exe() (the venv's MPICH), else PATH's."""
    if os.environ.get("MPIRUN"):
        return Path(os.environ["MPIRUN"]).absolute()
    beside = lmp_exe().parent / "mpirun"
    if beside.exists():
        return beside
    found = shutil.which("mpirun")
    return Path(found) if found else beside


def _as_list(v) -> list[str]:
    """A needs/args value as a list: None, "-", "a,b" (needs), "x y" (args) or a list."""
    if v is None:
        return []
    if isinstance(v, (list, tuple)):
        return [str(x) for x in v]
    v = str(v).strip()
    if v in ("", "-"):
        return []
    if "," in v and " " not in v:
        return v.split(",")
    return shlex.split(v)


def run_deck(exe, deck_path, needs, args, base_dir, env=None, mpi=None,
             scratch=None, timeout=None, keep=True):
    """Run one deck in a fresh scratch directory; return (rc, scratch_dir, wall_seconds).

    exe        the program (rlmp_exe(), lmp_exe() or any path)
    deck_path  the deck, relative to base_dir (or absolute)
    needs      files the deck reads, relative to base_dir: a list, "a,b" or "-"/None;
               copied to the same relative path in the scratch directory
    args       extra command-line arguments: a list or a string ("-var short 1")
    base_dir   the folder deck_path and needs are relative to
    env        extra environment variables (dict), on top of os.environ
               (e.g. {"RAYON_NUM_THREADS": "1"})
    mpi        None: run exe directly; N: run `mpirun -np N exe ...` (mpirun_exe())
    scratch    the directory to run in (created; must not exist or be empty);
               default a new tempfile.mkdtemp(prefix="rlmp-report.")
    timeout    seconds; a run past it is killed and rc is 124
    keep       False: remove the scratch directory afterwards (scratch_dir is
               then returned but no longer exists)

    wall_seconds is time.perf_counter() around the process (start-up, file output
    and all). The screen output is in scratch_dir/screen.txt, the log in
    scratch_dir/log.lammps. rc is the exit status (negative: killed by a signal).
    """
    base_dir = Path(base_dir)
    deck = Path(deck_path)
    src = deck if deck.is_absolute() else base_dir / deck
    if scratch is None:
        scratch_dir = Path(tempfile.mkdtemp(prefix="rlmp-report."))
    else:
        scratch_dir = Path(scratch)
        scratch_dir.mkdir(parents=True, exist_ok=True)
    shutil.copy2(src, scratch_dir / src.name)
    for f in _as_list(needs):
        dst = scratch_dir / f
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(base_dir / f, dst)
    cmd = [str(exe), "-in", src.name] + _as_list(args)
    if mpi is not None:
        cmd = [str(mpirun_exe()), "-np", str(int(mpi))] + cmd
    full_env = dict(os.environ)
    if env:
        full_env.update({k: str(v) for k, v in env.items()})
    with open(scratch_dir / "screen.txt", "wb") as screen:
        t0 = time.perf_counter()
        try:
            p = subprocess.run(cmd, cwd=scratch_dir, env=full_env, stdout=screen,
                               stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                               timeout=timeout)
            rc = p.returncode
        except subprocess.TimeoutExpired:
            rc = 124
        wall = time.perf_counter() - t0
    if not keep:
        shutil.rmtree(scratch_dir, ignore_errors=True)
    return rc, scratch_dir, wall


# Dump columns that hold integers (compared exactly, not measured).
INT_COLUMNS = frozenset({"id", "type", "mol", "ix", "iy", "iz", "proc", "procp1", "element"})


@dataclass
class Snapshot:
    """One snapshot of a LAMMPS text dump (dump atom/custom).

    step     the timestep
    box_lo   [xlo, ylo, zlo];  box_hi  [xhi, yhi, zhi]  (first two numbers of the
             box lines; a triclinic box's tilt factors are ignored)
    lengths  box_hi - box_lo (numpy array of 3)
    cols     the column names of the ITEM: ATOMS line
    ids      the id column as strings (row numbers when there is no id column),
             rows sorted by integer id when there is one
    data     numpy float array, one row per atom, one column per name (a value
             that is not a number, e.g. an element name, becomes nan)
    """
    step: int
    box_lo: np.ndarray
    box_hi: np.ndarray
    lengths: np.ndarray
    cols: list
    ids: list
    data: np.ndarray
    _index: dict = field(default_factory=dict, repr=False)

    def column(self, name: str) -> np.ndarray:
        """The column called name (KeyError if the dump has none)."""
        if not self._index:
            self._index.update({c: k for k, c in enumerate(self.cols)})
        return self.data[:, self._index[name]]

    def has(self, name: str) -> bool:
        """True when the dump has a column called name."""
        return name in self.cols


def _float(s: str) -> float:
    try:
        return float(s)
    except ValueError:
        return float("nan")


def parse_dump(path) -> list:
    """The snapshots of a LAMMPS text dump file, in file order (see Snapshot).

    Raises ValueError on a truncated or malformed snapshot.
    """
    lines = Path(path).read_text().split("\n")
    out = []
    i = 0
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        if i + 8 >= len(lines):
            raise ValueError(f"{path}: truncated snapshot header at line {i + 1}")
        step = int(lines[i + 1])
        n = int(lines[i + 3])
        lo, hi = [], []
        for d in range(3):
            t = lines[i + 5 + d].split()
            lo.append(float(t[0]))
            hi.append(float(t[1]))
        cols = lines[i + 8].split()[2:]
        if i + 9 + n > len(lines):
            raise ValueError(f"{path}: snapshot at step {step}: fewer than {n} rows")
        rows = [l.split() for l in lines[i + 9:i + 9 + n]]
        for r in rows:
            if len(r) != len(cols):
                raise ValueError(f"{path}: step {step}: row {' '.join(r)!r} has {len(r)} values")
        if "id" in cols:
            c = cols.index("id")
            rows.sort(key=lambda r: int(r[c]))
            ids = [r[c] for r in rows]
        else:
            ids = [str(k) for k in range(n)]
        try:
            data = np.array(rows, dtype=float).reshape(n, len(cols))
        except ValueError:
            data = np.array([[_float(v) for v in r] for r in rows], dtype=float).reshape(n, len(cols))
        lo_a, hi_a = np.array(lo), np.array(hi)
        out.append(Snapshot(step, lo_a, hi_a, hi_a - lo_a, cols, ids, data))
        i += 9 + n
    return out


_LOOP = re.compile(r"^Loop time of\s+(\S+)\s+on\s+(\d+)\s+procs?\s+for\s+(\d+)\s+steps\s+with\s+(\d+)\s+atoms")


def loop_times(log_path) -> list:
    """The X of every `Loop time of X on P procs for S steps with N atoms` line (one per run)."""
    out = []
    try:
        text = Path(log_path).read_text(errors="replace")
    except OSError:
        return out
    for line in text.split("\n"):
        m = _LOOP.match(line)
        if m:
            out.append(float(m.group(1)))
    return out


def loop_time(log_path):
    """Sum of the loop times of all runs of a log (seconds), None when it has none."""
    t = loop_times(log_path)
    return sum(t) if t else None


# LAMMPS's default timestep per unit style (Update::set_units).
_DEFAULT_DT = {"lj": 0.005, "real": 1.0, "metal": 0.001, "si": 1.0e-8, "cgs": 1.0e-8,
               "electron": 0.001, "micro": 2.0, "nano": 0.00045}


def timestep_segments(log_path) -> list:
    """[(first step, dt), ...]: the timestep in force from each run's first step on.

    Read from the log: `units` and `timestep X` command lines (as echoed, after
    variable substitution) set dt, the first row of each thermo block ("Step ..."
    header, then the first number of the next line) is where a run starts. A
    timestep changed inside a run (fix dt/reset) is not seen.
    """
    lines = Path(log_path).read_text(errors="replace").split("\n")
    dt = 0.005
    segs = []
    k = 0
    while k < len(lines):
        t = lines[k].split()
        if len(t) >= 2 and t[0] == "units" and t[1] in _DEFAULT_DT:
            dt = _DEFAULT_DT[t[1]]
        elif len(t) >= 2 and t[0] == "timestep":
            try:
                dt = float(t[1])
            except ValueError:
                pass  # `timestep ${dt}`: the substituted echo follows
        elif t and t[0] == "Step" and k + 1 < len(lines):
            u = lines[k + 1].split()
            if u:
                try:
                    step = int(float(u[0]))
                    # a new segment only where dt changes (runs in a row with
                    # one dt: time stays step x dt, with no summed round-off)
                    if not segs or segs[-1][1] != dt:
                        segs.append((step, dt))
                except ValueError:
                    pass
        k += 1
    return segs or [(0, dt)]


def sim_time(segments, step) -> float:
    """Simulated time at `step` from timestep_segments(): step x dt while dt is the
    first run's (counted from step 0), then the sum over the segments of steps x dt."""
    segs = sorted(segments)
    s0, dt0 = segs[0]
    t, prev_step, prev_dt = 0.0, 0, dt0
    for s, d in segs[1:]:
        if s > step:
            break
        t += (s - prev_step) * prev_dt
        prev_step, prev_dt = s, d
    return t + (step - prev_step) * prev_dt


def thermo_times(log_path) -> dict:
    """{step: simulated time} from the thermo rows of a log whose thermo_style prints
    `time` (header column "Time"): exact where the timestep changes within a run
    (fix dt/reset), which step x dt is not. Empty when no block has a Time column."""
    out = {}
    cols = None
    for line in Path(log_path).read_text(errors="replace").split("\n"):
        t = line.split()
        if t and t[0] == "Step":
            cols = t
            continue
        if cols is None or not t:
            continue
        if line.startswith("Loop time") or len(t) != len(cols):
            cols = None if line.startswith("Loop time") else cols
            continue
        if "Time" not in cols:
            continue
        try:
            out[int(float(t[0]))] = float(t[cols.index("Time")])
        except ValueError:
            continue
    return out


def column_max(snapshots) -> dict:
    """{column: largest finite |value| over all snapshots} (the floor of the relative metric)."""
    out = {}
    for s in snapshots:
        for c, name in enumerate(s.cols):
            col = s.data[:, c]
            col = col[np.isfinite(col)]
            m = float(np.max(np.abs(col))) if col.size else 0.0
            out[name] = max(out.get(name, 0.0), m)
    return out


_AXIS = {"x": 0, "xu": 0, "y": 1, "yu": 1, "z": 2, "zu": 2}
_VEL = ("vx", "vy", "vz")
_FRC = ("fx", "fy", "fz")


def _max_norm(s, names):
    idx = [s.cols.index(n) for n in names if n in s.cols]
    if not idx or s.data.shape[0] == 0:
        return 0.0
    return float(np.max(np.sqrt(np.sum(s.data[:, idx] ** 2, axis=1))))


def dump_deviation(ref, got, colmax) -> dict:
    """{column: largest deviation over the atoms} of snapshot `got` from `ref`.

    The metric of tests/common/sph.rs and tools/sph_envelope.sh:
      x y z (xu yu zu)  |a - b| / box length of that axis, whole box lengths removed
      vx vy vz          |a - b| / largest |v| of the ref snapshot
      fx fy fz          |a - b| / max(|a|, |b|, 1e-3 * largest |f| of the ref snapshot)
      other floats      |a - b| / max(|a|, |b|, 1e-3 * colmax[column])
    colmax: column_max() of the reference run's snapshots. Integer columns
    (INT_COLUMNS) are left out. A nan on one side only is an infinite deviation.
    Raises ValueError when step, columns or atom ids differ.
    """
    if ref.step != got.step:
        raise ValueError(f"snapshot at step {got.step}, reference {ref.step}")
    if ref.cols != got.cols:
        raise ValueError(f"step {ref.step}: columns {got.cols}, reference {ref.cols}")
    if ref.ids != got.ids:
        raise ValueError(f"step {ref.step}: {len(got.ids)} atoms, reference {len(ref.ids)} (or other ids)")
    vmax = _max_norm(ref, _VEL)
    fmax = _max_norm(ref, _FRC)
    out = {}
    with np.errstate(divide="ignore", invalid="ignore"):
        for c, name in enumerate(ref.cols):
            if name in INT_COLUMNS:
                continue
            a, b = ref.data[:, c], got.data[:, c]
            nan_a, nan_b = np.isnan(a), np.isnan(b)
            if np.any(nan_a != nan_b):
                out[name] = float("inf")
                continue
            ok = ~nan_a
            a, b = a[ok], b[ok]
            d = np.abs(a - b)
            if name in _AXIS:
                ln = ref.lengths[_AXIS[name]]
                if ln > 0:
                    d = np.abs((a - b) - ln * np.round((a - b) / ln))
                scale = np.full_like(d, ln)
            elif name in _VEL:
                scale = np.full_like(d, vmax)
            elif name in _FRC:
                scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), 1e-3 * fmax)
            else:
                scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), 1e-3 * colmax.get(name, 0.0))
            r = np.where(d == 0.0, 0.0, np.where(scale > 0, d / scale, np.inf))
            out[name] = float(np.max(r)) if r.size else 0.0
    return out


@dataclass
class ManifestDeck:
    """One line of a manifest (format of tests/decks/MANIFEST: deck status needs writes [args])."""
    deck: str          # as written (relative to base)
    status: int
    needs: list
    writes: list
    args: list
    base: Path         # the folder deck and needs are relative to


def manifest_base(manifest_path) -> Path:
    """The folder a manifest's paths are relative to: the repository root for
    inputs/MANIFEST (the thesis decks), tests/decks for tests/decks/MANIFEST and
    tests/decks/sph/MANIFEST; else the manifest's own folder."""
    p = Path(manifest_path).resolve()
    root = repo_root()
    if p == (root / "inputs" / "MANIFEST").resolve():
        return root
    decks = (root / "tests" / "decks").resolve()
    if p.parent == decks or p.parent.parent == decks:
        return decks
    return p.parent


def read_manifest(path, base=None) -> list:
    """The decks of a manifest file (see ManifestDeck); base defaults to manifest_base(path)."""
    base = Path(base) if base is not None else manifest_base(path)
    out = []
    for n, line in enumerate(Path(path).read_text().split("\n"), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        f = line.split()
        if len(f) < 4:
            raise ValueError(f"{path} line {n}: expected at least 4 fields: {line}")
        lst = (lambda s: [] if s == "-" else s.split(","))
        out.append(ManifestDeck(f[0], int(f[1]), lst(f[2]), lst(f[3]), f[4:], base))
    return out


def deck_skin(deck_file):
    """The value of the deck's `variable skin index X` line (a float), None if it has none."""
    for line in Path(deck_file).read_text().split("\n"):
        t = line.split()
        if len(t) >= 4 and t[0] == "variable" and t[1] == "skin" and t[2] == "index":
            try:
                return float(t[3])
            except ValueError:
                return None
    return None


def _cell(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        if v != v:
            return "nan"
        if v == 0.0:
            return "0"
        if abs(v) >= 1e4 or abs(v) < 1e-2:
            return f"{v:.2e}"
        return f"{v:.4g}"
    return str(v).replace("|", "\\|")


def write_table(path, header, rows, title=None) -> str:
    """Write a table to path and return its text.

    path ending in .csv: comma-separated, floats with repr() precision, no title;
    otherwise a markdown table (floats with 3-4 significant digits), preceded by
    `title` (a line of text, e.g. "## deck") when given. None cells are "-".
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".csv":
        import csv
        import io
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow(["" if v is None else (repr(v) if isinstance(v, float) else v) for v in r])
        text = buf.getvalue()
    else:
        lines = []
        if title:
            lines += [title, ""]
        lines.append("| " + " | ".join(str(h) for h in header) + " |")
        lines.append("|" + "|".join("---" for _ in header) + "|")
        for r in rows:
            lines.append("| " + " | ".join(_cell(v) for v in r) + " |")
        text = "\n".join(lines) + "\n"
    path.write_text(text)
    return text
