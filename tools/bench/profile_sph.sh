#!/usr/bin/env bash
# Profile rlmp on a small version of the SPH benchmark deck.
#
# Builds rlmp with line tables into target-prof/ (a separate target dir, so the
# shared target/ is not locked for long and its flags stay untouched), runs
# tools/bench/sph_bench.in once under `perf record` (or, when perf cannot
# record, under `valgrind --tool=callgrind`) and prints the hottest functions.
#
# Usage: tools/bench/profile_sph.sh [-n CELLS] [-H H] [-s STEPS] [-p THREADS] [-c]
#   -n CELLS    lattice cells per side (default 20: 8000 particles)
#   -H H        kernel radius in lattice spacings (default 1.5)
#   -s STEPS    time steps (default 50; callgrind is ~50x slower, keep it small)
#   -p THREADS  rlmp threads (default 1)
#   -c          use callgrind even when perf works
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
DECK="$ROOT/tools/bench/sph_bench.in"
CELLS=20
H=1.5
STEPS=50
THREADS=1
CALLGRIND=0
while getopts "n:H:s:p:ch" opt; do
    case "$opt" in
        n) CELLS="$OPTARG" ;;
        H) H="$OPTARG" ;;
        s) STEPS="$OPTARG" ;;
        p) THREADS="$OPTARG" ;;
        c) CALLGRIND=1 ;;
        *) sed -n '2,15p' "$0"; exit 1 ;;
    esac
done

TARGET="$ROOT/target-prof"
echo "== cargo build --release (line tables) into $TARGET" >&2
if ! (cd "$ROOT" && CARGO_TARGET_DIR="$TARGET" CARGO_PROFILE_RELEASE_DEBUG=line-tables-only \
        cargo build --release) >&2; then
    echo "profile_sph.sh: build failed" >&2
    exit 1
fi
RLMP="$TARGET/release/rlmp"

DIR="$(mktemp -d "${TMPDIR:-/tmp}/profile_sph.XXXXXX")"
echo "== scratch: $DIR" >&2
ARGS=(-in "$DECK" -nocite -var h "$H" -var n "$CELLS" -var steps "$STEPS")
export RAYON_NUM_THREADS="$THREADS" OMP_NUM_THREADS="$THREADS"

if [ "$CALLGRIND" = 0 ] && command -v perf > /dev/null \
    && perf record -o "$DIR/probe.data" -- true > /dev/null 2>&1; then
    (cd "$DIR" && perf record -F 1999 -o perf.data -- "$RLMP" "${ARGS[@]}") > "$DIR/screen.txt" 2>&1 \
        || { tail -n 5 "$DIR/screen.txt" >&2; exit 1; }
    grep '^Loop time' "$DIR/screen.txt"
    perf report -i "$DIR/perf.data" --stdio --no-children --sort symbol 2> /dev/null \
        | grep -v '^#' | grep -v '^$' | head -n 30
elif command -v valgrind > /dev/null; then
    (cd "$DIR" && valgrind --tool=callgrind --callgrind-out-file=callgrind.out \
        "$RLMP" "${ARGS[@]}") > "$DIR/screen.txt" 2>&1 \
        || { tail -n 5 "$DIR/screen.txt" >&2; exit 1; }
    callgrind_annotate "$DIR/callgrind.out" 2> /dev/null | head -n 40
else
    echo "profile_sph.sh: neither perf nor valgrind is usable" >&2
    exit 1
fi
echo "== profile data kept in $DIR" >&2
