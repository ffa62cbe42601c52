#!/usr/bin/env bash
# Instruction counts of rlmp's run loop (the time steps only, not input parsing or
# setup) under valgrind's callgrind: deterministic, so unaffected by other jobs on a
# shared machine, and good for A/B of two builds of rlmp.
#
# Usage: tools/bench/callgrind_loop.sh RLMP DECK [N_TOP] -- [rlmp args...]
#   RLMP   the rlmp executable (e.g. target/release/rlmp)
#   DECK   the deck (e.g. tools/bench/tube_bench.in)
#   N_TOP  functions to list (default 12)
# rlmp runs on one thread (RAYON_NUM_THREADS=1) in a scratch directory; the total
# and the hottest functions (self cost) of rlmp::engine::run::steps are printed.
# Keep the deck small (callgrind is ~50x slower), e.g.
#   tools/bench/callgrind_loop.sh target/release/rlmp tools/bench/tube_bench.in -- \
#       -var n 24 -var steps 20
set -uo pipefail
if [ $# -lt 2 ]; then
    sed -n '2,14p' "$0"
    exit 1
fi
RLMP="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
DECK="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"
shift 2
TOP=12
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
    TOP="$1"
    shift
fi
[ $# -gt 0 ] && [ "$1" = "--" ] && shift
command -v valgrind > /dev/null || { echo "callgrind_loop.sh: valgrind is not installed" >&2; exit 1; }
DIR="$(mktemp -d "${TMPDIR:-/tmp}/callgrind_loop.XXXXXX")"
(cd "$DIR" && RAYON_NUM_THREADS=1 OMP_NUM_THREADS=1 valgrind --tool=callgrind \
    --collect-atstart=no --toggle-collect='rlmp::engine::run::steps' \
    --callgrind-out-file=cg.out "$RLMP" -in "$DECK" -nocite "$@") > "$DIR/screen.txt" 2>&1 \
    || { tail -n 5 "$DIR/screen.txt" >&2; exit 1; }
grep -m1 '^Loop time' "$DIR/screen.txt"
callgrind_annotate "$DIR/cg.out" 2> /dev/null | grep -E 'PROGRAM TOTALS|^ *[0-9,]+ \(' \
    | head -n $((TOP + 1)) | sed -e 's/ \[[^]]*\]$//' -e 's/???://'
echo "== callgrind data kept in $DIR" >&2
