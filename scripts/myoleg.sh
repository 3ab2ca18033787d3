#!/usr/bin/env bash
# MyoLeg (MuJoCo) closed loop with the HillMuscle muscle-set FMU; docs/myoleg.md.
#   bash scripts/myoleg.sh [run options, e.g. --duration 9 --dt 0.001 --no-halving --fmi 3]
# Builds its own pinned venv (target/myoleg/venv), derives the muscle table from MyoLeg's MJCF,
# packages target/fmu/{fmi2,fmi3}/MyoLeg.fmu, checks the refusals, runs the three variants and
# the step halving; results (CSV, PNG, report.md) in results/myoleg/ (or $MYOLEG_OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=target/myoleg/venv
REQ=scripts/myoleg/requirements.txt
OUT=${MYOLEG_OUT:-results/myoleg}
PY=${PYTHON:-python3}
if [ ! -x "$VENV/bin/python" ] || ! cmp -s "$REQ" "$VENV/requirements.txt"; then
  echo "myoleg: creating $VENV from $REQ"
  rm -rf "$VENV"
  "$PY" -m venv "$VENV"
  "$VENV/bin/pip" install -q --disable-pip-version-check -r "$REQ"
  cp "$REQ" "$VENV/requirements.txt"
fi
mkdir -p "$OUT"
"$VENV/bin/python" scripts/myoleg/myoleg.py table "$OUT/MyoLeg.toml"
cargo run --release -q -p package -- --muscles "$OUT/MyoLeg.toml" --name MyoLeg
FMU=target/fmu/fmi2/MyoLeg.fmu
prev=""
for a in "$@"; do
  if [ "$prev" = "--fmi" ] && [ "$a" = "3" ] || [ "$a" = "--fmi=3" ]; then FMU=target/fmu/fmi3/MyoLeg.fmu; fi
  prev=$a
done
"$VENV/bin/python" scripts/myoleg/myoleg.py errors "$FMU"
"$VENV/bin/python" scripts/myoleg/myoleg.py run "$FMU" "$OUT" "$@"
