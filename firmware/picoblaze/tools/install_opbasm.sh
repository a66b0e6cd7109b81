#!/bin/sh
# Installs opbasm 1.3 (PyPI) into the current Python environment. Its setup.py needs
# use_2to3, which setuptools >= 58 removed, so the sdist is converted with lib2to3
# (Python <= 3.12) and installed as plain Python 3. Usage: install_opbasm.sh [python]
set -eu
PY=${1:-python3}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$PY" -m pip download --no-deps --no-binary :all: --no-build-isolation opbasm==1.3 -d "$TMP" >/dev/null 2>&1 || \
  "$PY" -c "import urllib.request,json,sys; d=json.load(urllib.request.urlopen('https://pypi.org/pypi/opbasm/1.3/json')); urllib.request.urlretrieve([u['url'] for u in d['urls'] if u['filename'].endswith('.tar.gz')][0], sys.argv[1]+'/opbasm-1.3.tar.gz')" "$TMP"
tar xzf "$TMP"/opbasm-1.3.tar.gz -C "$TMP"
cd "$TMP"/opbasm-1.3
"$PY" -m lib2to3 -w -n opbasm.py pb_update.py opbasm_lib >/dev/null 2>&1
sed -i 's/use_2to3 = True,//; s/^from ez_setup import use_setuptools//; s/^use_setuptools()//' setup.py
"$PY" -m pip install . >/dev/null
echo "opbasm installed: $(command -v opbasm || echo "(not on PATH)")"
