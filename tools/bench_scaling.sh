#!/usr/bin/env bash
# Scaling and memory benchmark: rlmp against the reference LAMMPS on the same deck at
# 10k, 100k and 1M particles, in one go.
#
# The deck is tools/bench/sph_bench.in with disordered positions (-var disorder 0.05,
# Tait water + Morris viscosity, periodic box of n^3 particles, neighbour list checked
# every step). For each size N and each parallel width P the deck runs as LAMMPS on P
# MPI ranks and as rlmp on P threads, interleaved, repeat by repeat; the best loop time
# is kept. Every size runs the same number of steps (-s), so that the neighbour
# rebuilds fall on the same steps at every size. Printed per row:
#   rate      particle-steps per second (millions), N*S/loop time
#   rel       the rate over the rate of the smallest size (linear cost: rel = 1)
#   B/atom    peak resident memory (GNU time's max RSS) over N, in bytes, P = 1 only
#             (under mpirun the RSS of the ranks is not summed)
#   ratio     rlmp's rate over LAMMPS's
#
# Usage: tools/bench_scaling.sh [-r REPEATS] [-N "CELLS..."] [-H H] [-s STEPS]
#                               [-p "P..."] [-B] [-k] [-h]
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DECK="$ROOT/tools/bench/sph_bench.in"
REPEATS=2
CELLS="22 47 100"   # 10,648 / 103,823 / 1,000,000 particles
H=2.0
STEPS=100
PLIST="1 2"
BUILD=1
KEEP=0
DISORDER=0.05

usage() {
    cat <<EOF
Usage: $0 [options]
  -r N      repeat each measurement N times, keep the best (default $REPEATS)
  -N LIST   lattice cells per box side, one size each (default "$CELLS")
  -H H      kernel radius in lattice spacings (default $H)
  -s N      time steps per run, the same at every size (default $STEPS)
  -p LIST   parallel widths: MPI ranks for LAMMPS, threads for rlmp (default "$PLIST")
  -B        do not run 'cargo build --release' (use the existing binary)
  -k        keep the scratch directories
  -h        this help
Environment: LMP (default .venv/bin/lmp), MPIRUN (default: mpirun next to lmp),
RLMP (default target/release/rlmp), TIME (GNU time, default /usr/bin/time).
EOF
}

while getopts "r:N:H:s:p:Bkh" opt; do
    case "$opt" in
        r) REPEATS="$OPTARG" ;;
        N) CELLS="$OPTARG" ;;
        H) H="$OPTARG" ;;
        s) STEPS="$OPTARG" ;;
        p) PLIST="$OPTARG" ;;
        B) BUILD=0 ;;
        k) KEEP=1 ;;
        h) usage; exit 0 ;;
        *) usage >&2; exit 1 ;;
    esac
done
die() { echo "bench_scaling.sh: $*" >&2; exit 1; }
for v in "$REPEATS" "$STEPS" $CELLS $PLIST; do
    case "$v" in '' | *[!0-9]* | 0) die "'$v' is not a positive integer" ;; esac
done

LMP="${LMP:-$ROOT/.venv/bin/lmp}"
[ -x "$LMP" ] || die "no LAMMPS at '$LMP': run tools/install_lammps.sh or set \$LMP"
if [ -z "${MPIRUN:-}" ]; then
    MPIRUN="$(dirname "$LMP")/mpirun"
    [ -x "$MPIRUN" ] || MPIRUN="$(command -v mpirun || true)"
fi
TIME="${TIME:-/usr/bin/time}"
[ -x "$TIME" ] || die "no GNU time at '$TIME' (apt-get install time, or set \$TIME)"
if [ "$BUILD" = 1 ] && [ -z "${RLMP:-}" ]; then
    echo "== cargo build --release" >&2
    (cd "$ROOT" && cargo build --release) >&2 || die "cargo build --release failed"
fi
RLMP="${RLMP:-${CARGO_TARGET_DIR:-$ROOT/target}/release/rlmp}"
[ -x "$RLMP" ] || die "no rlmp executable at $RLMP"

SCRATCH="$(mktemp -d "${TMPDIR:-/tmp}/bench_scaling.XXXXXX")" || die "mktemp failed"
[ "$KEEP" = 0 ] && trap 'rm -rf "$SCRATCH"' EXIT

steps_for() { echo "$STEPS"; }

# run_one ENGINE CELLS P TAG: prints "loop_s natoms maxrss_kb" or fails.
run_one() {
    local engine="$1" n="$2" p="$3" tag="$4"
    local dir="$SCRATCH/$engine-$n-$p-$tag" steps
    steps="$(steps_for "$n")"
    mkdir -p "$dir"
    local args=(-in "$DECK" -nocite -var disorder "$DISORDER" -var h "$H" -var n "$n" -var steps "$steps")
    local rc
    if [ "$engine" = lammps ]; then
        if [ "$p" = 1 ]; then
            (cd "$dir" && OMP_NUM_THREADS=1 "$TIME" -f "%M" -o rss.txt "$LMP" "${args[@]}") > "$dir/screen.txt" 2>&1
        else
            (cd "$dir" && OMP_NUM_THREADS=1 "$MPIRUN" -np "$p" "$LMP" "${args[@]}") > "$dir/screen.txt" 2>&1
        fi
    else
        (cd "$dir" && RAYON_NUM_THREADS="$p" "$TIME" -f "%M" -o rss.txt "$RLMP" "${args[@]}") > "$dir/screen.txt" 2>&1
    fi
    rc=$?
    local line
    line="$(grep -m1 '^Loop time of ' "$dir/screen.txt")"
    if [ "$rc" != 0 ] || [ -z "$line" ]; then
        echo "exit status $rc: $(tail -n 2 "$dir/screen.txt" | tr '\n' ' ')" >&2
        return 1
    fi
    set -- $line
    local rss="-"
    [ -s "$dir/rss.txt" ] && rss="$(tail -n 1 "$dir/rss.txt")"
    echo "$4 ${12} $rss"
    [ "$KEEP" = 1 ] || rm -rf "$dir"
}

declare -A BEST NAT RSS
echo "== scaling: sizes {$CELLS}^3, h = $H, $STEPS steps, P in {$PLIST}, best of $REPEATS" >&2
echo "   lmp: $LMP   rlmp: $RLMP   scratch: $SCRATCH" >&2
for rep in $(seq 1 "$REPEATS"); do
    for n in $CELLS; do
        for p in $PLIST; do
            for engine in lammps rlmp; do
                key="$engine:$n:$p"
                echo "   run $rep/$REPEATS: $engine n=$n P=$p ($(steps_for "$n") steps)" >&2
                out="$(run_one "$engine" "$n" "$p" "$rep")" || continue
                set -- $out
                if [ -z "${BEST[$key]:-}" ] || awk -v a="$1" -v b="${BEST[$key]}" 'BEGIN { exit !(a < b) }'; then
                    BEST[$key]="$1"
                fi
                NAT[$key]="$2"
                # the peak memory does not depend on the repeat: keep the smallest seen
                if [ "$3" != "-" ] && { [ -z "${RSS[$key]:-}" ] || [ "$3" -lt "${RSS[$key]}" ]; }; then
                    RSS[$key]="$3"
                fi
            done
        done
    done
done

echo
echo "Scaling: tools/bench/sph_bench.in -var disorder $DISORDER -var h $H, best of $REPEATS"
echo "rate = million particle-steps/s; rel = rate / rate at the smallest size; B/atom = max RSS / N (P = 1)"
echo
printf '%-9s %-2s %6s | %8s %5s %8s | %8s %5s %8s | %s\n' N P steps "LAMMPS" rel "B/atom" "rlmp" rel "B/atom" rlmp/LAMMPS
status=0
first="${CELLS%% *}"
for p in $PLIST; do
    for n in $CELLS; do
        row=()
        for engine in lammps rlmp; do
            key="$engine:$n:$p"; k0="$engine:$first:$p"
            if [ -n "${BEST[$key]:-}" ]; then
                s="$(steps_for "$n")"
                r="$(awk -v n="${NAT[$key]}" -v s="$s" -v t="${BEST[$key]}" 'BEGIN { printf "%.3f", n * s / t / 1e6 }')"
                rel="-"
                if [ -n "${BEST[$k0]:-}" ]; then
                    s0="$(steps_for "$first")"
                    rel="$(awk -v n="${NAT[$key]}" -v s="$s" -v t="${BEST[$key]}" -v n0="${NAT[$k0]}" -v s0="$s0" -v t0="${BEST[$k0]}" \
                        'BEGIN { printf "%.2f", (n * s / t) / (n0 * s0 / t0) }')"
                fi
                b="-"
                [ -n "${RSS[$key]:-}" ] && b="$(awk -v k="${RSS[$key]}" -v n="${NAT[$key]}" 'BEGIN { printf "%.0f", k * 1024 / n }')"
                row+=("$r" "$rel" "$b")
            else
                row+=("-" "-" "-"); status=1
            fi
        done
        ratio="n/a"
        if [ -n "${BEST[lammps:$n:$p]:-}" ] && [ -n "${BEST[rlmp:$n:$p]:-}" ]; then
            ratio="$(awk -v a="${BEST[lammps:$n:$p]}" -v b="${BEST[rlmp:$n:$p]}" 'BEGIN { printf "%.2fx", a / b }')"
        fi
        printf '%-9s %-2s %6s | %8s %5s %8s | %8s %5s %8s | %s\n' \
            "${NAT[rlmp:$n:$p]:-${NAT[lammps:$n:$p]:-?}}" "$p" "$(steps_for "$n")" "${row[@]}" "$ratio"
    done
done
pmax="$(echo $PLIST | tr ' ' '\n' | sort -n | tail -n 1)"
if [ "$pmax" != 1 ]; then
    line=""
    for n in $CELLS; do
        a="${BEST[rlmp:$n:1]:-}"; b="${BEST[rlmp:$n:$pmax]:-}"
        [ -n "$a" ] && [ -n "$b" ] && line="$line N=${NAT[rlmp:$n:1]} $(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.2fx", a / b }');"
    done
    [ -n "$line" ] && echo "rlmp $pmax threads / 1 thread:$line"
fi
exit "$status"
