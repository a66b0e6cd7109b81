#!/bin/sh
# Installs opbasm 1.3 (PyPI), the reference PicoBlaze assembler, into the Python
# environment given (default python3). Its setup.py uses use_2to3, which setuptools >= 58
# removed, so the wheel is built in a throw-away environment with setuptools < 58 (whose
# 2to3 step needs lib2to3, i.e. Python <= 3.12) and installed from there.
# Usage: install_opbasm.sh [python]
set -eu
PY=${1:-python3}
if "$PY" -c 'import opbasm_lib' 2>/dev/null; then exit 0; fi
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$PY" -m venv "$TMP/env"
"$TMP/env/bin/python" -m pip install -q "setuptools<58" wheel
"$TMP/env/bin/python" -m pip wheel -q --no-deps --no-build-isolation opbasm==1.3 -w "$TMP/wheels"
"$PY" -m pip install -q "$TMP"/wheels/opbasm-*.whl
echo "opbasm installed"
