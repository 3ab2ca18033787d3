#!/usr/bin/env bash
# Your model, your motion (docs/gait.md): an OpenSim model's muscles as a HillMuscle set
# FMU, driven by the model's musculotendon lengths over a motion, elastic and rigid
# tendon, law 2 and law 1, against reference forces; one row per muscle.
#
#   bash scripts/gait.sh --model FILE.osim --motion FILE.mot
#        [--excitations FILE.sto | --activation A] [--forces FILE.sto] [--out DIR]
#        [--skip-unsupported] [--name ID] [--start T] [--stop T] [--step H] [--fmi 2|3]
#
#   --excitations  OpenSim storage of excitations, one column per muscle (CMC's
#                  *_controls.sto; other columns ignored); each value held to the next row
#   --activation   instead: one constant excitation in [0, 1] for every muscle (default 0.1)
#   --forces       OpenSim storage of tendon forces per muscle (e.g. CMC's
#                  *_Actuation_force.sto): RMS and correlation in the report
#   --out          results (default results/gait-<model file stem>): report.md, report.csv,
#                  gait.png/.svg (pages gait-K.png beyond 24 muscles), the runs' CSVs,
#                  scenario.toml, lengths.csv and the FMU under fmu/
#   --skip-unsupported  leave muscles of unsupported classes out (listed) instead of stopping
#
# OpenSim 4.6 runs in its own pinned venv (target/gait/venv, made on first use, ~15 s;
# scripts/gait-lengths.sh); the set FMU comes from the prebuilt set library (no compiler
# per model). `cosim experiment gait` is this on the committed Gait10dof18musc walk.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
die() { echo "gait.sh: error: $*" >&2; exit 2; }

model= motion= exc= act= forces= out= name= start= stop= step=1e-3 fmi=2 skip=()
while [ $# -gt 0 ]; do
  case $1 in
    --model) model=${2:?--model needs a file}; shift 2 ;;
    --motion) motion=${2:?--motion needs a file}; shift 2 ;;
    --excitations) exc=${2:?--excitations needs a file}; shift 2 ;;
    --activation) act=${2:?--activation needs a value}; shift 2 ;;
    --forces) forces=${2:?--forces needs a file}; shift 2 ;;
    --out) out=${2:?--out needs a directory}; shift 2 ;;
    --name) name=${2:?--name needs an identifier}; shift 2 ;;
    --start) start=${2:?}; shift 2 ;;
    --stop) stop=${2:?}; shift 2 ;;
    --step) step=${2:?}; shift 2 ;;
    --fmi) fmi=${2:?}; shift 2 ;;
    --skip-unsupported) skip=(--skip-unsupported); shift ;;
    -h|--help) sed -n '2,25p' "$0"; exit 0 ;;
    *) die "unknown argument $1 (see --help)" ;;
  esac
done
[ -n "$model" ] || die "--model FILE.osim is required"
[ -n "$motion" ] || die "--motion FILE.mot is required"
[ -z "$exc" ] || [ -z "$act" ] || die "give --excitations or --activation, not both"
for f in "$model" "$motion" ${exc:+"$exc"} ${forces:+"$forces"}; do
  [ -f "$f" ] || die "$f: no such file"
done
case $fmi in 2|3) ;; *) die "--fmi $fmi: 2 or 3" ;; esac
absolute() { (cd "$(dirname "$1")" && echo "$(pwd)/$(basename "$1")"); }
model=$(absolute "$model"); motion=$(absolute "$motion")
[ -z "$exc" ] || exc=$(absolute "$exc")
[ -z "$forces" ] || forces=$(absolute "$forces")
stem=$(basename "${model%.*}")
out=${out:-results/gait-$stem}
mkdir -p "$out"; out=$(cd "$out" && pwd)
name=${name:-$(echo "$stem" | sed 's/[^A-Za-z0-9_]/_/g; s/^[^A-Za-z_]/_&/')}

t0=$(date +%s.%N)
lap() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f} s')" "$t0" "$(date +%s.%N)"; }
echo "==> set FMU $name from $model"
cargo build --release -q -p package -p harness --bin package --bin cosim
bin=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')/release
"$bin/package" --muscles "$model" --name "$name" --out "$out/fmu" --force-velocity eccentric-saturating \
  "${skip[@]}" >"$out/package.log" || { cat "$out/package.log" >&2; exit 1; }
grep -E "forces that are no muscle|unsupported classes|^  " "$out/package.log" || true
fmu=$out/fmu/fmi$fmi/$name.fmu
echo "    $fmu ($(lap))"

echo "==> musculotendon lengths with OpenSim 4.6"
bash scripts/gait-lengths.sh model --model "$model" --motion "$motion" --fmu "$fmu" --out "$out" \
  ${exc:+--excitations "$exc"} ${forces:+--forces "$forces"}
echo "    ($(lap))"

echo "==> elastic and rigid runs (cosim gait)"
drive=(--activation "${act:-0.1}")
[ -z "$exc" ] || drive=(--excitations "$out/excitations.csv")
"$bin/cosim" gait --fmu "$fmu" --lengths "$out/lengths.csv" "${drive[@]}" \
  ${forces:+--forces "$out/forces.csv"} --motion "$motion" --step "$step" \
  ${start:+--start "$start"} ${stop:+--stop "$stop"} --out "$out" >"$out/cosim.log" 2>&1 \
  || { cat "$out/cosim.log" >&2; exit 1; }
echo "    $out/report.md, report.csv, $(cd "$out" && ls gait*.png | tr '\n' ' ')($(lap) in all)"
