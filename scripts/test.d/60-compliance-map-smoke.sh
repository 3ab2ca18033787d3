#!/usr/bin/env bash
# The compliance map's bounded smoke (docs/compliance-map.md): the --quick grid (288
# points, 576 elastic-vs-rigid pairs) on a LocalCluster of 2 workers, then its own run
# again (every partition skipped), and the engine's tests including killing a worker
# mid-run. Under 90 s with the venv install (pinned, target/compliance-map/venv).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=target/compliance-map/ci-quick
rm -rf "$out"
start=$(date +%s)
bash scripts/compliance-map.sh --quick --workers 2 --out "$out"
test -s "$out/report.md" && test -s "$out/results.parquet" && ls "$out"/heatmap-*.png >/dev/null
again=$(bash scripts/compliance-map.sh --quick --workers 2 --out "$out")
grep -q "12 already done, 0 to run" <<<"$again" || { echo "$again"; echo "rerun did not skip" >&2; exit 1; }
bash scripts/compliance-map.sh --test
echo "compliance-map smoke: $(( $(date +%s) - start )) s"
