#!/usr/bin/env bash
# Measure LAMMPS's own envelope on the SPH test decks: how far LAMMPS moves
# when only the summation order changes.
#
# For every deck of tests/decks/sph/MANIFEST (THESIS=1: inputs/MANIFEST), or those named,
# run the reference LAMMPS three times in fresh scratch directories: as the
# deck stands, with a 30 % larger neighbour skin and with a 2x larger skin
# (`-var skin X`: the SPH decks read their skin from `variable skin index ...`;
# in a deck without one, LAMMPS's published examples, the `neighbor` line of the
# scratch copy is rewritten to the scaled skin).
# A 30 % larger skin often leaves LAMMPS's bins and so its summation order
# unchanged; the 2x skin changes them, and shows what in LAMMPS depends on the
# neighbour order.  Then compare the dumps the deck writes with those of the
# first run, snapshot by snapshot and atom by atom (matched by id), with the
# metric of tests/common/sph.rs:
#   x y z         |a - b| / box length of that axis (a difference of a whole
#                 box length, from remapping at different steps, counts as 0)
#   vx vy vz      |a - b| / largest |v| of the snapshot
#   fx fy fz      |a - b| / max(|a|, |b|, 1e-3 * largest |f| of the snapshot)
#   other floats  |a - b| / max(|a|, |b|, 1e-3 * largest |value| of the column
#                 over all snapshots)
# and write the largest deviation of each column to reference/sph/ENVELOPE
# (one line per deck, file and column: skin x1.3, skin x2), which the SPH
# tests print next to rlmp's own deviation.
#
# Usage: tools/sph_envelope.sh [deck ...]   (deck as in the manifest: sph/x.in)
# Environment: LMP (default <repo>/.venv/bin/lmp), ENVELOPE (output file,
#              default reference/sph/ENVELOPE; `-` prints to stdout only).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LMP="${LMP:-$ROOT/.venv/bin/lmp}"
# THESIS=1: the thesis decks of inputs/MANIFEST (paths relative to the repository
# root) into reference/inputs/ENVELOPE instead.
if [ "${THESIS:-0}" = 1 ]; then
    BASE="$ROOT"
    MANIFEST="$ROOT/inputs/MANIFEST"
    OUT="${ENVELOPE:-$ROOT/reference/inputs/ENVELOPE}"
else
    BASE="$ROOT/tests/decks"
    MANIFEST="$ROOT/tests/decks/sph/MANIFEST"
    OUT="${ENVELOPE:-$ROOT/reference/sph/ENVELOPE}"
fi
PYTHON="${PYTHON:-python3}"

if [ ! -x "$LMP" ]; then
    echo "sph_envelope.sh: no lmp at $LMP (run tools/install_lammps.sh or set LMP)" >&2
    exit 1
fi

SCRATCH="$(mktemp -d "${TMPDIR:-/tmp}/rlmp-env.XXXXXX")"
trap 'rm -rf "$SCRATCH"' EXIT

# run_deck DECK DIR NEEDS ARGS...: run DECK in the fresh directory DIR.
run_deck() {
    local deck="$1" dir="$2" needs="$3"
    shift 3
    mkdir -p "$dir"
    cp "$BASE/$deck" "$dir/"
    if [ "$needs" != "-" ]; then
        local f
        for f in ${needs//,/ }; do
            mkdir -p "$dir/$(dirname "$f")"
            cp "$BASE/$f" "$dir/$f"
        done
    fi
    if [ -n "${SKIN_FACTOR:-}" ]; then
        # a deck without `variable skin index` (LAMMPS's published examples): scale
        # the skin of its `neighbor SKIN bin` line in the scratch copy, as an
        # immediate variable (a ${name} in it becomes v_name)
        "$PYTHON" - "$dir/$(basename "$deck")" "$SKIN_FACTOR" <<'PY'
import re, sys
path, factor = sys.argv[1], sys.argv[2]
out = []
for line in open(path).read().split("\n"):
    m = re.match(r"^(\s*neighbor\s+)(\S+)(\s.*)?$", line)
    if m:
        skin = re.sub(r"\$\{(\w+)\}", r"v_\1", m.group(2))
        line = f"{m.group(1)}$({factor}*({skin})){m.group(3) or ''}"
    out.append(line)
open(path, "w").write("\n".join(out))
PY
    fi
    (cd "$dir" && "$LMP" -in "$(basename "$deck")" "$@" > screen.txt 2>&1) || {
        echo "sph_envelope.sh: LAMMPS failed on $deck $*" >&2
        tail -n 5 "$dir/screen.txt" >&2
        return 1
    }
}

# dumpdiff DECK A B C FILE...: print `DECK FILE COLUMN DEV(A,B) DEV(A,C)` lines.
dumpdiff() {
    "$PYTHON" - "$@" <<'PY'
import sys

deck, a_dir, dirs, files = sys.argv[1], sys.argv[2], sys.argv[3:5], sys.argv[5:]
# only dumps have an envelope (fix ave/chunk, ave/time, print files, *.txt, are
# compared by tests/common/sph.rs with the trajectory tolerance)
files = [f for f in files if not f.endswith(".txt")]


def snapshots(path):
    """List of (timestep, box lengths, column names, {id: row})."""
    lines = open(path).read().split("\n")
    out, i = [], 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            box = [float(l.split()[1]) - float(l.split()[0]) for l in lines[i + 5:i + 8]]
            cols = lines[i + 8].split()[2:]
            rows = {}
            for l in lines[i + 9:i + 9 + n]:
                t = l.split()
                key = t[cols.index("id")] if "id" in cols else str(len(rows))
                rows[key] = t
            out.append((step, box, cols, rows))
            i += 9 + n
        else:
            i += 1
    return out


POS = {"x": 0, "y": 1, "z": 2, "xu": 0, "yu": 1, "zu": 2}
VEL = ("vx", "vy", "vz")
FRC = ("fx", "fy", "fz")
def deviation(f, b_dir):
    """{column: largest deviation} between a_dir/f and b_dir/f."""
    sa, sb = snapshots(f"{a_dir}/{f}"), snapshots(f"{b_dir}/{f}")
    if len(sa) != len(sb):
        sys.exit(f"{deck} {f}: {len(sa)} vs {len(sb)} snapshots")
    worst = {}
    colmax = {}
    for _, _, cols, ra in sa:
        for c, name in enumerate(cols):
            m = max([abs(float(r[c])) for r in ra.values()] + [0.0])
            colmax[name] = max(colmax.get(name, 0.0), m)
    for (ta, box, cols, ra), (tb, _, cb, rb) in zip(sa, sb):
        if ta != tb or cols != cb or set(ra) != set(rb):
            sys.exit(f"{deck} {f}: snapshots differ in step, columns or ids")
        vi = [cols.index(c) for c in VEL if c in cols]
        vmax = max([sum(float(r[k]) ** 2 for k in vi) ** 0.5 for r in ra.values()] + [0.0])
        fi = [cols.index(c) for c in FRC if c in cols]
        fmax = max([sum(float(r[k]) ** 2 for k in fi) ** 0.5 for r in ra.values()] + [0.0])
        for c, name in enumerate(cols):
            if name in ("id", "type", "mol", "ix", "iy", "iz"):
                continue
            m = worst.get(name, 0.0)
            for key, r in ra.items():
                x, y = float(r[c]), float(rb[key][c])
                d = abs(x - y)
                if d == 0.0:
                    continue
                if name in POS:
                    scale = box[POS[name]]
                    d = abs((x - y) - scale * round((x - y) / scale))
                elif name in VEL:
                    scale = vmax
                elif name in FRC:
                    scale = max(abs(x), abs(y), 1e-3 * fmax)
                else:
                    scale = max(abs(x), abs(y), 1e-3 * colmax[name])
                m = max(m, d / scale if scale > 0 else float("inf"))
            worst[name] = m
    return worst


for f in files:
    w13, w20 = deviation(f, dirs[0]), deviation(f, dirs[1])
    for name in w13:
        print(f"{deck} {f} {name} {w13[name]:.3e} {w20[name]:.3e}")
PY
}

selected=("$@")
results="$SCRATCH/envelope.txt"
: > "$results"
while read -r deck status needs writes rest; do
    case "$deck" in ''|'#'*) continue ;; esac
    if [ ${#selected[@]} -gt 0 ]; then
        hit=0
        for s in "${selected[@]}"; do [ "$s" = "$deck" ] && hit=1; done
        [ $hit = 1 ] || continue
    fi
    skin="$(awk '$1 == "variable" && $2 == "skin" && $3 == "index" {print $4; exit}' "$BASE/$deck")"
    name="${deck%.in}"
    # shellcheck disable=SC2086 # REST is a word list
    run_deck "$deck" "$SCRATCH/$name/a" "$needs" $rest
    if [ -n "$skin" ]; then
        skin13="$("$PYTHON" -c "print(repr(1.3 * float('$skin')))")"
        skin20="$("$PYTHON" -c "print(repr(2.0 * float('$skin')))")"
        # shellcheck disable=SC2086
        run_deck "$deck" "$SCRATCH/$name/b" "$needs" $rest -var skin "$skin13"
        # shellcheck disable=SC2086
        run_deck "$deck" "$SCRATCH/$name/c" "$needs" $rest -var skin "$skin20"
    elif grep -q -E '^[[:space:]]*neighbor[[:space:]]' "$BASE/$deck"; then
        # shellcheck disable=SC2086
        SKIN_FACTOR=1.3 run_deck "$deck" "$SCRATCH/$name/b" "$needs" $rest
        # shellcheck disable=SC2086
        SKIN_FACTOR=2.0 run_deck "$deck" "$SCRATCH/$name/c" "$needs" $rest
    else
        echo "sph_envelope.sh: $deck has neither \`variable skin index\` nor a neighbor line" >&2
        exit 1
    fi
    # shellcheck disable=SC2086 # a list of file names
    dumpdiff "$deck" "$SCRATCH/$name/a" "$SCRATCH/$name/b" "$SCRATCH/$name/c" ${writes//,/ } | tee -a "$results"
done < "$MANIFEST"

if [ "$OUT" != "-" ]; then
    # the other decks' lines, read before the redirection below truncates $OUT
    # (grep finding none must not stop the script)
    kept="$SCRATCH/kept.txt"
    : > "$kept"
    if [ ${#selected[@]} -gt 0 ] && [ -f "$OUT" ]; then
        { grep -v '^#' "$OUT" || true; } | awk -v sel="${selected[*]}" \
            'BEGIN { n = split(sel, s, " "); for (i = 1; i <= n; i++) skip[s[i]] = 1 } !($1 in skip)' > "$kept"
    fi
    {
        echo "# LAMMPS's own envelope (tools/sph_envelope.sh): largest deviation of each dump"
        echo "# column between a run with the deck's skin and runs with a 30 % larger and a"
        echo "# 2x larger skin. Metric as in tests/common/sph.rs."
        echo "# deck file column dev_skin_x1.3 dev_skin_x2"
        # decks named on the command line replace their own lines; the others stay
        cat "$kept" "$results"
    } > "$OUT"
    echo "wrote $OUT"
fi
