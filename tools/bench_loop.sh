#!/usr/bin/env bash
# Loop-cost benchmark: N x `run M` in a label/next/jump loop against one
# `run N*M`, in rlmp and in the reference LAMMPS, side by side.
#
# Deck: tools/bench/loop_bench.in (a small 2D SPH fluid around a bonded tablet,
# hybrid/overlay sph/taitwater/morris + sph/heatconduction, fix sph). Modes:
#   one     1 x run N*M
#   loop    N x run M                      (every run: init + setup, as LAMMPS)
#   loopnp  N x run M pre no post no       (setup skipped after the first run)
#   base    1 x run 0                      (start-up and deck setup only)
# Each mode runs R times per engine, interleaved (LAMMPS, rlmp, LAMMPS, ...),
# on one thread (OMP_NUM_THREADS=1, RAYON_NUM_THREADS=1); the best CPU time
# (user + system, GNU time) of the process is kept: on a shared machine it
# varies much less than wall time. The table gives the time of each mode less
# `base` and the ratio to `one`: loop/one - 1 is what the N run setups cost
# (LAMMPS's setup reneighbours and recomputes forces every run); "per run ms"
# is that cost per loop iteration.
# The last line compares rlmp's and LAMMPS's final thermo rows of each mode.
#
# Usage: tools/bench_loop.sh [-r REPEATS] [-n NLOOP] [-m NRUN] [-B] [-k] [-h]
# Environment: LMP (default .venv/bin/lmp), RLMP (default target/release/rlmp,
# built unless -B), TIME_CMD (GNU time, default /usr/bin/time).
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DECK="$ROOT/tools/bench/loop_bench.in"
REPEATS=3
NLOOP=100
NRUN=10
BUILD=1
KEEP=0

usage() {
    cat <<USAGE
Usage: $0 [options]
  -r N   repeat each measurement N times, keep the best (default $REPEATS)
  -n N   loop iterations (default $NLOOP)
  -m M   steps per run in the loop (default $NRUN)
  -B     do not run 'cargo build --release'
  -k     keep the scratch directories (their path is printed)
  -h     this help
USAGE
}

while getopts "r:n:m:Bkh" opt; do
    case "$opt" in
        r) REPEATS="$OPTARG" ;;
        n) NLOOP="$OPTARG" ;;
        m) NRUN="$OPTARG" ;;
        B) BUILD=0 ;;
        k) KEEP=1 ;;
        h) usage; exit 0 ;;
        *) usage >&2; exit 1 ;;
    esac
done
for v in "$REPEATS" "$NLOOP" "$NRUN"; do
    case "$v" in
        '' | *[!0-9]* | 0) echo "bench_loop.sh: '$v' is not a positive integer" >&2; exit 1 ;;
    esac
done
die() { echo "bench_loop.sh: $*" >&2; exit 1; }

LMP="${LMP:-$ROOT/.venv/bin/lmp}"
[ -x "$LMP" ] || die "no LAMMPS at '$LMP': run tools/install_lammps.sh or set \$LMP"
if [ "$BUILD" = 1 ] && [ -z "${RLMP:-}" ]; then
    echo "== cargo build --release" >&2
    (cd "$ROOT" && cargo build --release) >&2 || die "cargo build --release failed"
fi
RLMP="${RLMP:-${CARGO_TARGET_DIR:-$ROOT/target}/release/rlmp}"
[ -x "$RLMP" ] || die "no rlmp at '$RLMP'"

TIME="${TIME_CMD:-/usr/bin/time}"
[ -x "$TIME" ] || die "no GNU time at '$TIME' (set TIME_CMD)"

SCRATCH="$(mktemp -d "${TMPDIR:-/tmp}/bench_loop.XXXXXX")" || die "mktemp failed"
if [ "$KEEP" = 0 ]; then trap 'rm -rf "$SCRATCH"' EXIT; else echo "scratch: $SCRATCH" >&2; fi

TOTAL=$((NLOOP * NRUN))
MODES="base one loop loopnp"
mode_args() {
    case "$1" in
        base) echo "-var nloop 1 -var nrun 0" ;;
        one) echo "-var nloop 1 -var nrun $TOTAL" ;;
        loop) echo "-var nloop $NLOOP -var nrun $NRUN" ;;
        loopnp) echo "-var nloop $NLOOP -var nrun $NRUN -var pre no -var post no" ;;
    esac
}

# run_one ENGINE MODE: wall seconds of one run (the process), or fails
run_one() {
    local engine="$1" mode="$2" exe
    local dir="$SCRATCH/$engine-$mode"
    mkdir -p "$dir"
    if [ "$engine" = lammps ]; then exe="$LMP"; else exe="$RLMP"; fi
    local rc
    # shellcheck disable=SC2046 # word list
    (cd "$dir" && OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1 "$TIME" -o time.txt -f "%U %S" \
        "$exe" -in "$DECK" -nocite $(mode_args "$mode") > screen.txt 2>&1)
    rc=$?
    [ "$rc" = 0 ] || { echo "$engine $mode: exit status $rc" >&2; tail -n 3 "$dir/screen.txt" >&2; return 1; }
    awk 'NF == 2 { printf "%.4f\n", $1 + $2 }' "$dir/time.txt" | tail -n 1
}

declare -A BEST
for rep in $(seq 1 "$REPEATS"); do
    for mode in $MODES; do
        for engine in lammps rlmp; do
            echo "== repeat $rep: $engine $mode" >&2
            t="$(run_one "$engine" "$mode")" || exit 2
            key="$engine-$mode"
            if [ -z "${BEST[$key]:-}" ] || awk -v a="$t" -v b="${BEST[$key]}" 'BEGIN { exit !(a < b) }'; then
                BEST[$key]="$t"
            fi
        done
    done
done

natoms="$(grep -m1 -o 'with [0-9]* atoms' "$SCRATCH/rlmp-one/screen.txt" | awk '{print $2}')"
echo "Loop benchmark (tools/bench/loop_bench.in): $natoms atoms, $NLOOP x run $NRUN vs run $TOTAL, best of $REPEATS"
printf '%-8s %-34s %12s %12s %12s %12s\n' engine mode "CPU s" "less base" "/ one" "per run ms"
for engine in lammps rlmp; do
    base="${BEST[$engine-base]}"
    one="${BEST[$engine-one]}"
    for mode in one loop loopnp; do
        t="${BEST[$engine-$mode]}"
        case "$mode" in
            one) label="1 x run $TOTAL" ;;
            loop) label="$NLOOP x run $NRUN" ;;
            loopnp) label="$NLOOP x run $NRUN pre no post no" ;;
        esac
        awk -v e="$engine" -v l="$label" -v t="$t" -v b="$base" -v o="$one" -v n="$NLOOP" -v m="$mode" 'BEGIN {
            net = t - b; neto = o - b;
            per = (m == "one") ? "-" : sprintf("%.3f", 1000 * (net - neto) / n);
            printf "%-8s %-34s %12.4f %12.4f %12.3f %12s\n", e, l, t, net, (neto > 0 ? net / neto : 0), per }'
    done
done
awk -v a="${BEST[rlmp-one]}" -v b="${BEST[rlmp-base]}" -v c="${BEST[lammps-one]}" -v d="${BEST[lammps-base]}" \
    'BEGIN { printf "rlmp/LAMMPS speed on one run: %.2fx\n", (c - d) / (a - b) }'
# the final thermo rows of rlmp and LAMMPS, mode by mode
for mode in one loop loopnp; do
    r="$(grep -E "^ +$TOTAL " "$SCRATCH/rlmp-$mode/screen.txt" | tail -n 1 | awk '{$1=$1};1')"
    l="$(grep -E "^ +$TOTAL " "$SCRATCH/lammps-$mode/screen.txt" | tail -n 1 | awk '{$1=$1};1')"
    echo "final row $mode: rlmp [$r] LAMMPS [$l]"
done
