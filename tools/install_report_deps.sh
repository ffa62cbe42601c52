#!/usr/bin/env bash
# Install what tools/report.py (and tools/report_wp.py, tools/thesis/*_analysis.py)
# need into the repository's .venv: numpy and matplotlib.
#
# Idempotent: when the venv's python already imports both, nothing is installed.
# The venv itself comes from tools/install_lammps.sh (run it first); only PyPI is
# contacted (pip). Prints the venv's python on success; exits non-zero on failure.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
PY="$VENV/bin/python"

deps_ok() {
    "$PY" -c 'import numpy, matplotlib; matplotlib.use("Agg"); import matplotlib.pyplot' \
        > /dev/null 2>&1
}

if [ ! -x "$PY" ]; then
    echo "install_report_deps.sh: no $PY (run tools/install_lammps.sh first)" >&2
    exit 1
fi
if deps_ok; then
    echo "$PY"
    exit 0
fi

PKGS=(numpy matplotlib)
PIP_OPTS=(--disable-pip-version-check --quiet)
if "$PY" -m pip --version > /dev/null 2>&1; then
    "$PY" -m pip install "${PIP_OPTS[@]}" "${PKGS[@]}" >&2
else
    # a venv made --without-pip (see tools/install_lammps.sh): the system pip installs into it
    python3 -m pip --python "$PY" install "${PIP_OPTS[@]}" "${PKGS[@]}" >&2
fi

if ! deps_ok; then
    echo "install_report_deps.sh: numpy/matplotlib still not importable by $PY" >&2
    exit 1
fi
echo "$PY"
