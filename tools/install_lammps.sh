#!/usr/bin/env bash
# Install the reference LAMMPS (22 Jul 2025, Update 4) into .venv at the repo root.
#
# Idempotent: an existing .venv whose lmp already reports the right version is
# reused. Only PyPI is contacted (pip). Prints the path of the lmp executable
# on success; exits non-zero on any failure.
set -euo pipefail

LAMMPS_VERSION="2025.7.22.4.0"
MPICH_VERSION="5.0.2"
EXPECTED_BANNER="LAMMPS (22 Jul 2025 - Update 4)"

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
LMP="$VENV/bin/lmp"

lmp_ok() {
    [ -x "$LMP" ] || return 1
    local out
    out="$(cd "${TMPDIR:-/tmp}" && echo 'quit' | "$LMP" -log none -nocite 2>&1)" || return 1
    [ "${out%%$'\n'*}" = "$EXPECTED_BANNER" ]
}

if lmp_ok; then
    echo "$LMP"
    exit 0
fi

PKGS=("lammps==$LAMMPS_VERSION" "mpich==$MPICH_VERSION")
PIP_OPTS=(--disable-pip-version-check --quiet)

install_into_venv() {
    if [ ! -x "$VENV/bin/python" ]; then
        if ! python3 -m venv "$VENV" >&2; then
            # No ensurepip (e.g. Debian without python3-venv): make the venv
            # without pip and install into it with the system pip.
            echo "install_lammps.sh: python3 -m venv failed; retrying --without-pip" >&2
            rm -rf "$VENV"
            python3 -m venv --without-pip "$VENV" >&2
        fi
    fi
    if "$VENV/bin/python" -m pip --version > /dev/null 2>&1; then
        "$VENV/bin/python" -m pip install "${PIP_OPTS[@]}" "${PKGS[@]}" >&2
    else
        python3 -m pip --python "$VENV/bin/python" install "${PIP_OPTS[@]}" "${PKGS[@]}" >&2
    fi
}

install_into_venv || true
if ! lmp_ok; then
    # A stale or moved .venv (scripts hold absolute paths): start afresh once.
    echo "install_lammps.sh: $LMP not usable; recreating $VENV" >&2
    rm -rf "$VENV"
    install_into_venv
fi

if ! lmp_ok; then
    echo "install_lammps.sh: $LMP missing or not '$EXPECTED_BANNER'" >&2
    exit 1
fi
echo "$LMP"
