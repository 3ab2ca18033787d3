#!/usr/bin/env bash
# The gait data check (issue 10): recompute frames of the committed musculotendon lengths
# data/opensim/Gait10dof18musc/walk_lengths.csv with OpenSim 4.6 in its own venv
# (target/gait/venv: the 72 MB opensim wheel, ~15 s to install once; the check ~2 s).
set -euo pipefail
cd "$(dirname "$0")/../.."
bash scripts/gait-lengths.sh --check
