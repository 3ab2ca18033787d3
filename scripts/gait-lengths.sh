#!/usr/bin/env bash
# Musculotendon lengths of OpenSim's Gait10dof18musc over its walking motion, for
# `cosim experiment gait` (docs/experiments.md "gait", data/opensim/README.md).
#
#   bash scripts/gait-lengths.sh            recompute data/opensim/Gait10dof18musc/walk_lengths.csv
#                                           with OpenSim 4.6 (the committed file; the experiment
#                                           itself needs no OpenSim)
#   bash scripts/gait-lengths.sh --check    the test: recompute a few frames with OpenSim and
#                                           compare with the committed CSV
#                                           (tests/python/test_gait_lengths.py; also run by
#                                           scripts/test.sh through scripts/test.d/50-gait-opensim.sh)
#   bash scripts/gait-lengths.sh --cmc DIR  re-extract walk_cmc_excitations.csv / walk_cmc_forces.csv
#                                           from CMC's walk_subject_controls.sto and
#                                           walk_subject_Actuation_force.sto in DIR (no OpenSim)
#
# Installs its own pinned venv (opensim==4.6, the wheel opensim-4.6-2 cp311 manylinux_2_28,
# 72 MB, ~15 s; numpy, scipy, pytest) in target/gait/venv (GAIT_VENV overrides it;
# GAIT_PYTHON uses that interpreter instead of a venv). The pins are the bench's
# (bench/python/requirements.txt); OpenSim 4.6's wheel needs CPython 3.11.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

if [ -n "${GAIT_PYTHON:-}" ]; then
  py=$GAIT_PYTHON
else
  venv=${GAIT_VENV:-$root/target/gait/venv}
  [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check \
    opensim==4.6 numpy==2.4.6 scipy==1.17.1 pytest==9.2.0
  py=$venv/bin/python
fi

case "${1:-}" in
  "") "$py" scripts/gait_lengths.py lengths ;;
  --check) GAIT_REQUIRE_OPENSIM=1 "$py" -m pytest -q -ra -p no:cacheprovider --noconftest \
    tests/python/test_gait_lengths.py tests/python/test_gait_workflow.py ;;
  --cmc) "$py" scripts/gait_lengths.py cmc --src "${2:?--cmc needs a directory}" ;;
  model) shift; "$py" scripts/gait_lengths.py model "$@" ;;
  *) echo "usage: $0 [--check | --cmc DIR | model ARGS (scripts/gait.sh)]" >&2; exit 2 ;;
esac
