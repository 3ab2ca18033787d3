#!/usr/bin/env bash
# The gait data check (issue 10) and the one-command workflow (issue 19, docs/gait.md), in
# OpenSim 4.6's own venv (target/gait/venv: the 72 MB opensim wheel, ~15 s to install once):
# frames of the committed musculotendon lengths recomputed (~2 s), then scripts/gait.sh on
# Gait2354 with CMC's data and its refusals (tests/python/test_gait_workflow.py, ~30 s).
set -euo pipefail
cd "$(dirname "$0")/../.."
bash scripts/gait-lengths.sh --check
