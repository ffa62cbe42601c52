#!/usr/bin/env bash
# Regenerate reference/ from the reference LAMMPS.
#
# For every deck listed in tests/decks/MANIFEST, then in tests/decks/sph/MANIFEST (the
# SPH decks; their paths are relative to tests/decks/ too) and then in inputs/MANIFEST
# (the thesis decks, paths relative to the repository root, e.g. inputs/dcm.in): run `$LMP -in <deck> [args]` in a fresh
# scratch directory (holding a copy of the deck and of its `needs`), check the
# exit status against the manifest and that every listed output exists, then
# store into reference/<deck without .in>/:
#   log.lammps        the log file LAMMPS wrote
#   <writes...>       the dump/data/print files listed in the manifest
#   status            the exit status
#   error.txt         (error decks) the first ERROR line of the screen output
# Each deck is run twice and the two runs are compared (log files with timing
# lines removed, other outputs byte for byte) to make sure it is deterministic.
#
# Usage: tools/make_reference.sh [deck ...]     (default: every deck)
# Environment: LMP   the lmp executable (default: <repo>/.venv/bin/lmp)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LMP="${LMP:-$ROOT/.venv/bin/lmp}"
MANIFEST="$ROOT/tests/decks/MANIFEST"
SPH_MANIFEST="$ROOT/tests/decks/sph/MANIFEST"
THESIS_MANIFEST="$ROOT/inputs/MANIFEST"
TIMEOUT="${TIMEOUT:-120}"

if [ ! -x "$LMP" ]; then
    echo "make_reference.sh: no lmp at $LMP (run tools/install_lammps.sh or set LMP)" >&2
    exit 1
fi

SCRATCH="$(mktemp -d "${TMPDIR:-/tmp}/rlmp-ref.XXXXXX")"
trap 'rm -rf "$SCRATCH"' EXIT

# Lines of a log that depend on timing or on the machine.
strip_timing() {
    grep -v -E '^(Loop time|Performance:|[0-9.]+% CPU use|Total wall time|Per MPI rank memory| +[a-zA-Z_/ ]+ CPU = |Section \||-{20}|(Pair|Bond|Neigh|Comm|Output|Modify|Other) +\|)' "$1" || true
}

# run_deck BASE DECK DIR NEEDS ARGS: run DECK (relative to BASE, with the extra
# command-line ARGS) in the fresh directory DIR; prints the exit status.
run_deck() {
    local base="$1" deck="$2" dir="$3" needs="$4" args="$5"
    mkdir -p "$dir"
    cp "$base/$deck" "$dir/"
    if [ "$needs" != "-" ]; then
        local f
        # (a list without spaces: split at the commas, not with IFS, which would
        # also split ARGS below)
        for f in ${needs//,/ }; do
            mkdir -p "$dir/$(dirname "$f")"
            cp "$base/$f" "$dir/$f"
        done
    fi
    local rc=0
    # shellcheck disable=SC2086 # ARGS is a word list
    (cd "$dir" && timeout "$TIMEOUT" "$LMP" -in "$(basename "$deck")" $args > screen.txt 2>&1) || rc=$?
    echo "$rc"
}

failed=0
selected=("$@")
while read -r base deck status needs writes rest; do
    case "$deck" in ''|'#'*) continue ;; esac
    if [ ${#selected[@]} -gt 0 ]; then
        hit=0
        for s in "${selected[@]}"; do [ "$s" = "$deck" ] && hit=1; done
        [ $hit = 1 ] || continue
    fi
    name="${deck%.in}"
    a="$SCRATCH/$name/a"; b="$SCRATCH/$name/b"
    rc_a="$(run_deck "$base" "$deck" "$a" "$needs" "$rest")"
    rc_b="$(run_deck "$base" "$deck" "$b" "$needs" "$rest")"
    ok=1
    if [ "$rc_a" != "$status" ] || [ "$rc_b" != "$status" ]; then
        echo "FAIL $deck: exit status $rc_a/$rc_b, manifest says $status" >&2
        tail -n 5 "$a/screen.txt" >&2
        ok=0
    fi
    files=()
    if [ "$writes" != "-" ]; then IFS=',' read -r -a files <<< "$writes"; fi
    for f in "${files[@]}"; do
        if [ ! -f "$a/$f" ]; then
            echo "FAIL $deck: expected output $f not written" >&2; ok=0
        elif ! cmp -s "$a/$f" "$b/$f"; then
            echo "FAIL $deck: $f differs between two runs (not deterministic)" >&2; ok=0
        fi
    done
    if ! diff <(strip_timing "$a/log.lammps") <(strip_timing "$b/log.lammps") > /dev/null; then
        echo "FAIL $deck: log.lammps differs between two runs (beyond timing lines)" >&2; ok=0
    fi
    # Files written but not listed in the manifest (besides inputs and screen).
    extra="$(cd "$a" && find . -type f ! -name log.lammps ! -name screen.txt ! -name "$(basename "$deck")" | sed 's|^\./||' | sort)"
    for f in $extra; do
        listed=0
        for g in "${files[@]}"; do [ "$g" = "$f" ] && listed=1; done
        if [ "$needs" != "-" ]; then
            for g in ${needs//,/ }; do [ "$g" = "$f" ] && listed=1; done
        fi
        [ $listed = 1 ] || { echo "FAIL $deck: writes $f, which the manifest does not list" >&2; ok=0; }
    done
    if [ $ok = 0 ]; then failed=1; continue; fi

    out="$ROOT/reference/$name"
    rm -rf "$out"
    mkdir -p "$out"
    cp "$a/log.lammps" "$out/"
    for f in "${files[@]}"; do
        mkdir -p "$out/$(dirname "$f")"
        cp "$a/$f" "$out/$f"
    done
    echo "$rc_a" > "$out/status"
    if [ "$status" != 0 ]; then
        grep -m 1 '^ERROR' "$a/screen.txt" > "$out/error.txt" || {
            echo "FAIL $deck: no ERROR line on screen" >&2; failed=1; }
    fi
    echo "ok   $deck -> reference/$name"
done < <(sed "s|^|$ROOT/tests/decks |" "$MANIFEST" "$SPH_MANIFEST"
         [ -f "$THESIS_MANIFEST" ] && sed "s|^|$ROOT |" "$THESIS_MANIFEST")

exit $failed
