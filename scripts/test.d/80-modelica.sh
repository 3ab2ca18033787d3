#!/usr/bin/env bash
# The Modelica twin (modelica/HillMuscle/package.mo) against the packaged HillMuscle FMU
# (docs/modelica.md): the pure-Python `modelica` toolchain (PyPI, 0.0.205, Python >= 3.12)
# in its own pinned venv target/modelica/venv runs the check models of
# tests/modelica/HillMuscleChecks.mo; tests/modelica/compare.py runs the same cases through
# target/fmu/fmi2|fmi3/HillMuscle.fmu with fmpy (.venv) and fails if any case differs by
# more than its solver-derived tolerance. Then a negative control: a copy of the package
# with one parameter default altered by 0.1 % must fail the same comparison.
# About 80 s (creating the venv once: about 10 s more with a warm pip cache).
set -euo pipefail
cd "$(dirname "$0")/../.."
start=$(date +%s)

# A Python >= 3.12 (the toolchain needs it): pyenv's versions first, then PATH.
is_312() { "$1" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 12) else 1)' 2>/dev/null; }
py=""
candidates=()
pyenv_root=${PYENV_ROOT:-$HOME/.pyenv}
if command -v pyenv >/dev/null 2>&1; then pyenv_root=$(pyenv root); fi
for d in $(ls -d "$pyenv_root"/versions/3.* 2>/dev/null | sort -V -r); do
  candidates+=("$d/bin/python3")
done
for name in python3.14 python3.13 python3.12 python3; do
  if command -v "$name" >/dev/null 2>&1; then candidates+=("$(command -v "$name")"); fi
done
for c in "${candidates[@]}"; do
  if [ -x "$c" ] && is_312 "$c"; then py=$c; break; fi
done
if [ -z "$py" ]; then
  echo "80-modelica: no Python >= 3.12 found (looked in $pyenv_root/versions/3.* and for" \
       "python3.14/3.13/3.12/python3 on PATH); the 'modelica' toolchain needs one." >&2
  exit 1
fi

venv=target/modelica/venv
req=tests/modelica/requirements.txt
if [ ! -x "$venv/bin/python" ] || ! is_312 "$venv/bin/python"; then
  rm -rf "$venv"
  "$py" -m venv "$venv"
fi
stamp="$venv/.requirements"
if ! cmp -s "$req" "$stamp"; then
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$req"
  cp "$req" "$stamp"
fi
echo "toolchain: $("$venv/bin/python" -c 'import sys, importlib.metadata as m; print("Python", sys.version.split()[0], "modelica", m.version("modelica"))')"

for v in fmi2 fmi3; do
  [ -f "target/fmu/$v/HillMuscle.fmu" ] || {
    echo "80-modelica: target/fmu/$v/HillMuscle.fmu missing (cargo run --release -p package)" >&2
    exit 1
  }
done

mkdir -p target/modelica
.venv/bin/python tests/modelica/compare.py --twin-python "$venv/bin/python" \
  --markdown target/modelica/agreement.md

# Negative control: tendonShapeFactor's default 3.0 -> 3.003 in a copy of the package.
bad=target/modelica/package-altered.mo
sed 's/tendonShapeFactor(unit = "1", min = 1e-3, max = 1e4) = 3.0 /tendonShapeFactor(unit = "1", min = 1e-3, max = 1e4) = 3.003 /' \
  modelica/HillMuscle/package.mo >"$bad"
if cmp -s modelica/HillMuscle/package.mo "$bad"; then
  echo "80-modelica: the negative control did not alter the package (pattern not found)" >&2
  exit 1
fi
if HILLMUSCLE_MODELICA_PACKAGE="$bad" .venv/bin/python tests/modelica/compare.py \
     --twin-python "$venv/bin/python" --cases Twitch >target/modelica/negative-control.log 2>&1; then
  cat target/modelica/negative-control.log
  echo "80-modelica: an altered twin (JT = 3.003) passed the comparison: the check cannot fail" >&2
  exit 1
fi
grep '^| twitch' target/modelica/negative-control.log | head -1
echo "negative control: the altered twin (JT = 3.003) fails, as it must"
echo "80-modelica: $(( $(date +%s) - start )) s"
