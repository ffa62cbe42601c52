#!/usr/bin/env bash
# Issue 10's benchmark, in one invocation: rlmp against the reference LAMMPS on
#   - the short variant of every thesis deck in inputs/MANIFEST
#     (tools/report.py speed: P threads against P MPI ranks, interleaved),
#   - the SPH benchmark deck with disordered positions and the membrane tube in fluid
#     (tools/bench_sph.sh -H "" -D H -T H),
# and a summary: every row's LAMMPS/rlmp loop-time ratio against the 5x goal.
#
# Usage: tools/bench_all.sh [-r REPEATS] [-p "P..."] [-n CELLS] [-B] [-h]
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
REPEATS=3
PLIST="1 2"
CELLS=37
BUILD=1
usage() {
    cat <<EOF
Usage: $0 [options]
  -r N      repeats per measurement, best kept (default $REPEATS)
  -p LIST   parallel widths (default "$PLIST")
  -n N      lattice cells per side of the SPH benchmark decks (default $CELLS)
  -B        do not run 'cargo build --release'
  -h        this help
Writes tools/results/speed/SPEED.md (thesis decks) and tools/results/speed/BENCH_ALL.md
(the summary). Needs .venv (tools/install_lammps.sh, tools/install_report_deps.sh).
EOF
}
while getopts "r:p:n:Bh" opt; do
    case "$opt" in
        r) REPEATS="$OPTARG" ;;
        p) PLIST="$OPTARG" ;;
        n) CELLS="$OPTARG" ;;
        B) BUILD=0 ;;
        h) usage; exit 0 ;;
        *) usage >&2; exit 1 ;;
    esac
done
cd "$ROOT" || exit 1
PY="$ROOT/.venv/bin/python"
[ -x "$PY" ] || { echo "bench_all.sh: no $PY (run tools/install_lammps.sh)" >&2; exit 1; }
if [ "$BUILD" = 1 ]; then
    cargo build --release >&2 || { echo "bench_all.sh: cargo build --release failed" >&2; exit 1; }
fi
OUT="$ROOT/tools/results/speed"
mkdir -p "$OUT"
widths="$(echo $PLIST | tr ' ' ',')"
status=0
"$PY" tools/report.py speed -r "$REPEATS" --widths "$widths" || status=1
sph="$(mktemp)"
trap 'rm -f "$sph"' EXIT
tools/bench_sph.sh -B -r "$REPEATS" -n "$CELLS" -p "$PLIST" -H "" -D 2.0 -T 2.4 | tee "$sph" || status=1

{
    echo "## Issue 10: LAMMPS loop time / rlmp loop time (tools/bench_all.sh, best of $REPEATS)"
    echo
    echo "| scene | P | LAMMPS/rlmp | >= 5x |"
    echo "|---|---|---|---|"
    # thesis decks: from speed.csv (deck, P, rlmp loop, LAMMPS loop, speed-up loop, ...)
    "$PY" - "$OUT/speed.csv" <<'EOF'
import csv, sys
with open(sys.argv[1]) as f:
    for row in csv.DictReader(f):
        s = row.get("speed-up loop", "")
        try:
            v = float(s)
            print(f"| {row['deck']} | {row['P']} | {v:.2f} | {'yes' if v >= 5 else 'no'} |")
        except ValueError:
            print(f"| {row['deck']} | {row['P']} | n/a | no |")
EOF
    # SPH benchmark rows: "dis:2.0   1  | ... | 2.31x"
    awk -F'|' '/^(dis|tube|lat):/ { split($1, a, " "); r = $4; gsub(/[ x]/, "", r);
        ok = (r + 0 >= 5) ? "yes" : "no";
        printf "| tools/bench %s (%s^3 sites) | %s | %s | %s |\n", a[1], cells, a[2], r, ok }' cells="$CELLS" "$sph"
} > "$OUT/BENCH_ALL.md"
echo
cat "$OUT/BENCH_ALL.md"
grep -q '| no |' "$OUT/BENCH_ALL.md" && echo "goal (rlmp >= 5x LAMMPS in every row): not met"
exit "$status"
