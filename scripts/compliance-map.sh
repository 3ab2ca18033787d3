#!/usr/bin/env bash
# The tendon-compliance map (docs/compliance-map.md): elastic- vs rigid-tendon HillMuscle
# runs over LTs/LMopt, tendon strain, movement duration, activation and direction, on a
# dask.distributed cluster.
#
#   bash scripts/compliance-map.sh                        the full grid (10,800 points, 21,600
#                                                         pairs, 32,400 simulations) on a
#                                                         LocalCluster, one worker per core
#   bash scripts/compliance-map.sh --quick                288 points (576 pairs), the CI smoke
#   bash scripts/compliance-map.sh --scheduler tcp://HOST:8786   on an existing cluster (its
#                                                         workers need this venv's packages,
#                                                         the package on PYTHONPATH and the FMU
#                                                         at the same path)
#   bash scripts/compliance-map.sh --bench                throughput with 1 and 2 workers,
#                                                         both engines side by side
#   bash scripts/compliance-map.sh --test                 the engine's tests (pytest), incl.
#                                                         killing a worker mid-run
# Further options go to `python -m compliance_map run` (--workers N, --out DIR, --limit N,
# --partition-size N, --engine set|single: a partition's simulations of one duration as the
# muscles of one muscle-set FMU (default), or one HillMuscle simulation each; same results). Results: target/compliance-map/{full,quick}/ (results.parquet,
# results.csv.gz, heatmap-*.png, report.md). A rerun skips the partitions already written.
#
# Installs its own pinned venv (scripts/compliance_map/requirements.txt) in
# target/compliance-map/venv (COMPLIANCE_MAP_VENV overrides it) and packages the FMUs if
# target/fmu/fmi2/HillMuscle.fmu or the prebuilt set library (the set engine packages its
# set FMUs around it, `package --muscles ... --no-build`) is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

venv=${COMPLIANCE_MAP_VENV:-$root/target/compliance-map/venv}
req=scripts/compliance_map/requirements.txt
stamp=$venv/.requirements.sha256
want=$(sha256sum "$req" | cut -d' ' -f1)
if [ ! -x "$venv/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "[compliance-map] installing the pinned venv in $venv"
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$req"
  echo "$want" > "$stamp"
fi
py=$venv/bin/python
export PYTHONPATH=$root/scripts${PYTHONPATH:+:$PYTHONPATH}

if [ ! -f target/fmu/fmi2/HillMuscle.fmu ] || [ ! -f target/release/libMuscleSet.so ] \
   || [ ! -x target/release/package ]; then
  cargo run --release -p package
fi

case "${1:-}" in
  --test) shift; exec "$py" -m pytest -q -ra -p no:cacheprovider scripts/compliance_map/tests "$@" ;;
  --bench) shift; exec "$py" -m compliance_map bench "$@" ;;
  *) exec "$py" -m compliance_map run "$@" ;;
esac
