#!/usr/bin/env bash
# SPH benchmark: rlmp against the reference LAMMPS on the same deck, in one go.
#
# Runs three scenes, for each kernel radius h and each parallel width P:
#   lat   tools/bench/sph_bench.in (Tait water + Morris viscosity, periodic box,
#         n^3 particles on a perfect simple-cubic lattice),
#   dis   the same deck with disordered positions (-var disorder 0.05: every
#         particle displaced by up to 5 % of the spacing per dimension),
#   tube  tools/bench/tube_bench.in (a bonded membrane tube in SPH water:
#         hybrid/overlay sph/taitwater/morris + soft, bonds, spring/self,
#         viscous, addforce; n^3 lattice sites),
# each run as LAMMPS on P MPI ranks (mpirun -np P, OMP_NUM_THREADS=1),
# rlmp on P threads (RAYON_NUM_THREADS=P, OMP_NUM_THREADS=P). Each measurement
# is repeated (-r) and the best loop time is kept, because the machine is
# shared. The loop time is read from the log's line
#   Loop time of X on P procs for S steps with N atoms
# and turned into particle-steps per second = N*S/X.
#
# Usage: tools/bench_sph.sh [-r REPEATS] [-n CELLS] [-s STEPS] [-H "H..."]
#                           [-D "H..."] [-x DISORDER] [-T "H..."]
#                           [-p "P..."] [-B] [-k] [-h]
# See tools/bench/README.md for how to read the output.
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DECK="$ROOT/tools/bench/sph_bench.in"
TUBE="$ROOT/tools/bench/tube_bench.in"

REPEATS=3
CELLS=37        # 37^3 = 50653 particles
STEPS=200
HLIST="1.5 2.0"
DLIST="1.5 2.0 2.5"
DISORDER=0.05
TLIST="2.4"
PLIST="1 2"
BUILD=1
KEEP=0

usage() {
    cat <<EOF
Usage: $0 [options]
  -r N      repeat each measurement N times, keep the best (default $REPEATS)
  -n N      lattice cells per box side, N^3 particles (default $CELLS)
  -s N      time steps per run (default $STEPS)
  -H LIST   kernel radii h (lattice spacings) of the perfect-lattice deck
            (default "$HLIST"; "" skips it)
  -D LIST   kernel radii h of the disordered deck (default "$DLIST"; "" skips it)
  -x D      disorder: displacement bound in lattice spacings (default $DISORDER)
  -T LIST   kernel radii h of the membrane tube deck (default "$TLIST"; "" skips it)
  -p LIST   parallel widths: MPI ranks for LAMMPS, threads for rlmp (default "$PLIST")
  -B        do not run 'cargo build --release' (use the existing binary)
  -k        keep the scratch directories (their path is printed)
  -h        this help
Environment: LMP (lmp executable; default .venv/bin/lmp from
tools/install_lammps.sh), MPIRUN (default: mpirun next to lmp), RLMP (rlmp
executable; default target/release/rlmp after cargo build --release),
RLMP_BASE (a second rlmp executable, e.g. a build of an earlier commit: run
interleaved with the others, and a before/after table rlmp vs RLMP_BASE added).
Exit status: 0 all ran; 2 LAMMPS ran but rlmp failed or is missing; 1 LAMMPS
could not run (bad setup).
EOF
}

while getopts "r:n:s:H:D:x:T:p:Bkh" opt; do
    case "$opt" in
        r) REPEATS="$OPTARG" ;;
        n) CELLS="$OPTARG" ;;
        s) STEPS="$OPTARG" ;;
        H) HLIST="$OPTARG" ;;
        D) DLIST="$OPTARG" ;;
        x) DISORDER="$OPTARG" ;;
        T) TLIST="$OPTARG" ;;
        p) PLIST="$OPTARG" ;;
        B) BUILD=0 ;;
        k) KEEP=1 ;;
        h) usage; exit 0 ;;
        *) usage >&2; exit 1 ;;
    esac
done
shift $((OPTIND - 1))
if [ $# -gt 0 ]; then
    echo "bench_sph.sh: unexpected argument '$1'" >&2
    usage >&2
    exit 1
fi
for v in "$REPEATS" "$CELLS" "$STEPS"; do
    case "$v" in
        '' | *[!0-9]* | 0) echo "bench_sph.sh: '$v' is not a positive integer" >&2; exit 1 ;;
    esac
done

die() { echo "bench_sph.sh: $*" >&2; exit 1; }

# ---------------------------------------------------------------- LAMMPS
LMP="${LMP:-$ROOT/.venv/bin/lmp}"
if [ ! -x "$LMP" ]; then
    die "no LAMMPS at '$LMP': run tools/install_lammps.sh or set \$LMP"
fi
LMP="$(cd "$(dirname "$LMP")" && pwd)/$(basename "$LMP")"
if [ -z "${MPIRUN:-}" ]; then
    if [ -x "$(dirname "$LMP")/mpirun" ]; then
        MPIRUN="$(dirname "$LMP")/mpirun"
    else
        MPIRUN="$(command -v mpirun || true)"
    fi
fi
[ -f "$DECK" ] || die "deck $DECK missing"
[ -f "$TUBE" ] || die "deck $TUBE missing"
# The cases: SCENE:H, SCENE one of lat (perfect lattice), dis (disordered), tube.
CASES=()
for h in $HLIST; do CASES+=("lat:$h"); done
for h in $DLIST; do CASES+=("dis:$h"); done
for h in $TLIST; do CASES+=("tube:$h"); done
[ "${#CASES[@]}" -gt 0 ] || die "no cases: -H, -D and -T are all empty"

# ---------------------------------------------------------------- rlmp
SCRATCH="$(mktemp -d "${TMPDIR:-/tmp}/bench_sph.XXXXXX")" || die "mktemp failed"
if [ "$KEEP" = 0 ]; then
    trap 'rm -rf "$SCRATCH"' EXIT
fi

RLMP_PROBLEM=""
if [ "$BUILD" = 1 ] && [ -z "${RLMP:-}" ]; then
    echo "== cargo build --release" >&2
    if ! (cd "$ROOT" && cargo build --release) > "$SCRATCH/build.txt" 2>&1; then
        tail -n 20 "$SCRATCH/build.txt" >&2
        RLMP_PROBLEM="cargo build --release failed (output above)"
    fi
fi
if [ -z "${RLMP:-}" ]; then
    RLMP="${CARGO_TARGET_DIR:-$ROOT/target}/release/rlmp"
    case "$RLMP" in /*) ;; *) RLMP="$ROOT/$RLMP" ;; esac
fi
if [ -z "$RLMP_PROBLEM" ] && [ ! -x "$RLMP" ]; then
    RLMP_PROBLEM="no rlmp executable at $RLMP"
fi

# ---------------------------------------------------------------- runs
# run_one ENGINE CASE P TAG: runs the case's deck once in a fresh directory;
# prints the loop time on success, or returns non-zero and leaves the reason in
# $dir/why.txt.
run_one() {
    local engine="$1" case="$2" p="$3" tag="$4"
    local scene="${case%%:*}" h="${case#*:}"
    local dir="$SCRATCH/$engine-$scene-h$h-p$p-$tag"
    mkdir -p "$dir"
    local args
    case "$scene" in
        lat) args=(-in "$DECK" -var disorder 0) ;;
        dis) args=(-in "$DECK" -var disorder "$DISORDER") ;;
        tube) args=(-in "$TUBE") ;;
    esac
    args+=(-nocite -var h "$h" -var n "$CELLS" -var steps "$STEPS")
    local rc
    if [ "$engine" = lammps ]; then
        if [ "$p" = 1 ]; then
            (cd "$dir" && OMP_NUM_THREADS=1 "$LMP" "${args[@]}") > "$dir/screen.txt" 2>&1
        else
            (cd "$dir" && OMP_NUM_THREADS=1 "$MPIRUN" -np "$p" "$LMP" "${args[@]}") \
                > "$dir/screen.txt" 2>&1
        fi
        rc=$?
    else
        local exe="$RLMP"
        [ "$engine" = base ] && exe="$RLMP_BASE"
        (cd "$dir" && RAYON_NUM_THREADS="$p" OMP_NUM_THREADS="$p" "$exe" "${args[@]}") \
            > "$dir/screen.txt" 2>&1
        rc=$?
    fi
    local line
    line="$(grep -m1 '^Loop time of ' "$dir/log.lammps" 2>/dev/null \
            || grep -m1 '^Loop time of ' "$dir/screen.txt" 2>/dev/null)"
    if [ "$rc" != 0 ] || [ -z "$line" ]; then
        {
            printf 'exit status %s: ' "$rc"
            grep -m1 -E '^(ERROR|panicked|thread .* panicked)' "$dir/screen.txt" \
                || tail -n 3 "$dir/screen.txt"
        } > "$dir/why.txt"
        return 1
    fi
    # Loop time of X on P procs for S steps with N atoms
    set -- $line
    local t="$4" s="$9" n="${12}"
    if [ "$s" != "$STEPS" ]; then
        echo "log says $s steps, expected $STEPS: $line" > "$dir/why.txt"
        return 1
    fi
    # Final thermo row (step == STEPS): second column is Temp, for a sanity check.
    local temp
    temp="$(awk -v s="$STEPS" '$1 == s && NF >= 5 { t = $2 } END { print t }' "$dir/log.lammps")"
    echo "$t $n ${temp:-nan}"
}

declare -A BEST NATOMS TEMP SPREAD FAILED
best_of() {   # best_of KEY TIME NATOMS TEMP
    local key="$1"
    if [ -z "${BEST[$key]:-}" ] || awk -v a="$2" -v b="${BEST[$key]}" 'BEGIN { exit !(a < b) }'; then
        BEST[$key]="$2"
    fi
    NATOMS[$key]="$3"
    TEMP[$key]="$4"
    SPREAD[$key]="${SPREAD[$key]:-} $2"
}

echo "== SPH benchmark: $CELLS^3 sites, $STEPS steps, cases {${CASES[*]}}, P in {$PLIST}, best of $REPEATS" >&2
echo "   lmp:  $LMP" >&2
if [ -n "$RLMP_PROBLEM" ]; then
    echo "   rlmp: UNAVAILABLE: $RLMP_PROBLEM" >&2
else
    echo "   rlmp: $RLMP" >&2
fi
ENGINES="lammps rlmp"
if [ -n "${RLMP_BASE:-}" ]; then
    [ -x "$RLMP_BASE" ] || die "RLMP_BASE '$RLMP_BASE' is not an executable"
    RLMP_BASE="$(cd "$(dirname "$RLMP_BASE")" && pwd)/$(basename "$RLMP_BASE")"
    ENGINES="lammps rlmp base"
    echo "   base: $RLMP_BASE" >&2
fi
echo "   scratch: $SCRATCH" >&2

for p in $PLIST; do
    if [ "$p" != 1 ] && [ -z "$MPIRUN" ]; then
        die "no mpirun found for $p MPI ranks (set \$MPIRUN)"
    fi
done

# Interleave the engines, repeat by repeat, so that load from other users of
# the machine hits both alike.
for rep in $(seq 1 "$REPEATS"); do
    for h in "${CASES[@]}"; do
        for p in $PLIST; do
            for engine in $ENGINES; do
                key="$engine:$h:$p"
                if [ "$engine" = rlmp ] && [ -n "$RLMP_PROBLEM" ]; then
                    continue
                fi
                [ -n "${FAILED[$key]:-}" ] && continue
                echo "   run $rep/$REPEATS: $engine $h P=$p" >&2
                if out="$(run_one "$engine" "$h" "$p" "$rep")"; then
                    best_of "$key" $out
                else
                    FAILED[$key]="$(tr '\n' ' ' < "$SCRATCH/$engine-${h%%:*}-h${h#*:}-p$p-$rep/why.txt")"
                    echo "   ... FAILED: ${FAILED[$key]}" >&2
                fi
            done
        done
    done
done

# ---------------------------------------------------------------- table
rate() { awk -v n="$1" -v s="$STEPS" -v t="$2" 'BEGIN { printf "%.3f", n * s / t / 1e6 }'; }
percore() { awk -v n="$1" -v s="$STEPS" -v t="$2" -v p="$3" 'BEGIN { printf "%.3f", n * s / t / p / 1e6 }'; }
spread() {    # (worst - best) / best over the repeats, in %
    echo "$1" | awk '{ b = $1; w = $1; for (i = 2; i <= NF; i++) { if ($i < b) b = $i; if ($i > w) w = $i }
                      printf "%.0f%%", 100 * (w - b) / b }'
}

echo
echo "SPH benchmark: $CELLS^3 lattice sites, $STEPS steps, best of $REPEATS"
echo "cases: lat = tools/bench/sph_bench.in (perfect lattice), dis = the same with"
echo "-var disorder $DISORDER, tube = tools/bench/tube_bench.in (membrane tube in fluid); h in spacings"
echo "rates in million particle-steps per second; P = MPI ranks (LAMMPS) = threads (rlmp)"
echo
printf '%-9s %-2s | %-30s | %-30s | %s\n' "" "" "LAMMPS" "rlmp" ""
printf '%-9s %-2s | %8s %8s %6s %5s | %8s %8s %6s %5s | %s\n' \
    case P rate "/core" loop_s sprd rate "/core" loop_s sprd rlmp/LAMMPS
status=0
notes=()
gate=PASS
goal=PASS
for h in "${CASES[@]}"; do
    for p in $PLIST; do
        cols=()
        for engine in lammps rlmp; do
            key="$engine:$h:$p"
            if [ -n "${BEST[$key]:-}" ]; then
                cols+=("$(rate "${NATOMS[$key]}" "${BEST[$key]}")"
                       "$(percore "${NATOMS[$key]}" "${BEST[$key]}" "$p")"
                       "$(printf '%.3f' "${BEST[$key]}")"
                       "$(spread "${SPREAD[$key]}")")
            else
                cols+=("-" "-" "-" "-")
            fi
        done
        lk="lammps:$h:$p"; rk="rlmp:$h:$p"
        ratio="n/a"
        if [ -n "${BEST[$lk]:-}" ] && [ -n "${BEST[$rk]:-}" ]; then
            ratio="$(awk -v a="${BEST[$lk]}" -v b="${BEST[$rk]}" 'BEGIN { printf "%.2fx", a / b }')"
            awk -v a="${BEST[$lk]}" -v b="${BEST[$rk]}" 'BEGIN { exit !(a / b >= 2) }' || gate=FAIL
            awk -v a="${BEST[$lk]}" -v b="${BEST[$rk]}" 'BEGIN { exit !(a / b >= 5) }' || goal=FAIL
            if [ "${NATOMS[$lk]}" != "${NATOMS[$rk]}" ]; then
                notes+=("$h P=$p: atom counts differ (LAMMPS ${NATOMS[$lk]}, rlmp ${NATOMS[$rk]})")
            fi
            # Same deck, same seed: the final temperatures must agree closely
            # (they differ only by summation order; ~1e-5 relative after 200 steps).
            bad="$(awk -v a="${TEMP[$lk]}" -v b="${TEMP[$rk]}" 'BEGIN {
                d = a - b; if (d < 0) d = -d; m = (a < 0 ? -a : a);
                print (a == "nan" || b == "nan" || m == 0 || d / m > 1e-3) ? 1 : 0 }')"
            if [ "$bad" = 1 ]; then
                notes+=("$h P=$p: final Temp differs: LAMMPS ${TEMP[$lk]}, rlmp ${TEMP[$rk]} (rlmp result suspect)")
            fi
        else
            [ "$gate" = FAIL ] || gate="n/a (not every case ran)"
            [ "$goal" = FAIL ] || goal="n/a (not every case ran)"
        fi
        printf '%-9s %-2s | %8s %8s %6s %5s | %8s %8s %6s %5s | %s\n' \
            "$h" "$p" "${cols[@]}" "$ratio"
        [ -n "${FAILED[$lk]:-}" ] && { notes+=("LAMMPS $h P=$p FAILED: ${FAILED[$lk]}"); status=1; }
        if [ -n "${FAILED[$rk]:-}" ]; then
            notes+=("rlmp $h P=$p FAILED: ${FAILED[$rk]}")
            [ "$status" = 0 ] && status=2
        fi
    done
done
if [ -n "${RLMP_BASE:-}" ]; then
    echo
    echo "before/after: rlmp ($RLMP) against RLMP_BASE ($RLMP_BASE), best loop times"
    printf '%-9s %-2s | %8s %8s | %s\n' case P base_s rlmp_s rlmp/base
    for h in "${CASES[@]}"; do
        for p in $PLIST; do
            a="${BEST[base:$h:$p]:-}"; b="${BEST[rlmp:$h:$p]:-}"
            if [ -n "$a" ] && [ -n "$b" ]; then
                printf '%-9s %-2s | %8.3f %8.3f | %s\n' "$h" "$p" "$a" "$b" \
                    "$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.2fx", a / b }')"
                bad="$(awk -v a="${TEMP[base:$h:$p]}" -v b="${TEMP[rlmp:$h:$p]}" 'BEGIN {
                    d = a - b; if (d < 0) d = -d; m = (a < 0 ? -a : a);
                    print (a == "nan" || b == "nan" || m == 0 || d / m > 1e-3) ? 1 : 0 }')"
                [ "$bad" = 1 ] && notes+=("$h P=$p: final Temp differs: base ${TEMP[base:$h:$p]}, rlmp ${TEMP[rlmp:$h:$p]}")
            else
                printf '%-9s %-2s | %8s %8s | n/a\n' "$h" "$p" "${a:--}" "${b:--}"
            fi
        done
    done
fi
if [ -n "$RLMP_PROBLEM" ]; then
    notes+=("rlmp not run: $RLMP_PROBLEM")
    [ "$status" = 0 ] && status=2
fi
echo
echo "gate (issue 3: rlmp >= 2x LAMMPS in every row): $gate"
echo "goal (issue 10: rlmp >= 5x LAMMPS in every row): $goal"
# Thread scaling of rlmp: the rate at the widest P over the rate at P = 1.
pmax="$(echo $PLIST | tr ' ' '\n' | sort -n | tail -n 1)"
if [ "$pmax" != 1 ] && echo " $PLIST " | grep -q ' 1 '; then
    line=""
    for h in "${CASES[@]}"; do
        a="${BEST[rlmp:$h:1]:-}"; b="${BEST[rlmp:$h:$pmax]:-}"
        if [ -n "$a" ] && [ -n "$b" ]; then
            line="$line $h $(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.2fx", a / b }');"
        fi
    done
    [ -n "$line" ] && echo "rlmp $pmax threads / 1 thread:$line"
fi
[ "$gate" = FAIL ] && echo "(profile rlmp with tools/bench/profile_sph.sh; see tools/bench/README.md)"
if [ "${#notes[@]}" -gt 0 ]; then
    echo
    for n in "${notes[@]}"; do echo "note: $n"; done
fi
[ "$KEEP" = 1 ] && echo "scratch directories kept in $SCRATCH"
exit "$status"
