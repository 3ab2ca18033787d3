#!/usr/bin/env bash
# Windows binaries of the FMUs, tested under wine (docs/windows.md).
#
# 1. Installs its Debian packages (Rust 1.96 with its std sources, MinGW-w64, wine; the
#    package tool takes rustup's x86_64-pc-windows-gnu std instead of Debian's Rust when
#    it is installed, HILLMUSCLE_WINDOWS_RUST=rustup|debian forces a route) and
#    builds the FMUs with `cargo run --release -p package -- --windows`, into
#    target/windows/fmu (so target/fmu, which other runs may rewrite meanwhile, is left
#    as it is).
# 2. Every FMU's DLL (HillMuscle, Limb, HangingLoad, Gait10dof18musc; FMI 2 win64 and
#    FMI 3 x86_64-windows) exports every fmi2*/fmi3* function its Linux .so exports.
# 3. scripts/windows/driver.c, built for Linux (gcc) and Windows (MinGW-w64), runs the
#    isometric twitch (LTs = 0.0615 m, L = 0.1845 m, activation 1 from 0.1 s to 0.13 s,
#    300 steps of 1 ms) through FMI 2 CS and FMI 3 CS of HillMuscle, and a twitch of one
#    muscle of Gait10dof18musc (all 18 tendon forces printed); the Windows build under
#    wine, loading the DLL out of the FMU, must print exactly what the Linux build prints
#    with the .so (%.17g: the same doubles); a wrong token is refused with the same log
#    message on both.
# From an empty target/windows on 2 cores (measured at load 5-6, docs/windows.md):
# about 1.5 min with rustup's std, 3-4.5 min with Debian's (std compiled too); under
# 30-50 s when cached.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
start=$SECONDS
mkdir -p target
fail() {
  echo "70-windows: FAIL: $*" >&2
  exit 1
}
elapsed() { echo "70-windows: $1 ($((SECONDS - start)) s so far)"; }

packages=(rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 wine64 wine)
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q 'install ok installed'; }
need=()
for pkg in "${packages[@]}"; do
  installed "$pkg" || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ]; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    apt-get update -qq || true
    DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -qq "${need[@]}" \
      >target/windows-apt.log 2>&1 || {
      tail -20 target/windows-apt.log >&2
      fail "apt-get could not install ${need[*]} (see target/windows-apt.log)"
    }
  else
    fail "missing Debian packages ${need[*]}; install them as root: apt-get install ${packages[*]}"
  fi
fi
elapsed "packages: ${packages[*]}"

# 1. The FMUs with their Windows DLLs.
pkg_start=$SECONDS
fmus=target/windows/fmu
cargo run --release -p package -- --windows --out "$fmus" >target/windows-package.log 2>&1 || {
  tail -40 target/windows-package.log >&2
  fail "cargo run --release -p package -- --windows --out $fmus (log: target/windows-package.log)"
}
route=$(grep -o '(Windows DLLs, [a-z]* route)' target/windows-package.log | head -1)
elapsed "package --windows took $((SECONDS - pkg_start)) s $route"

work=target/windows/test
rm -rf "$work"
mkdir -p "$work/bin"
cflags=(-O2 -std=c99 -Wall -Wextra -Werror)
cc "${cflags[@]}" -o "$work/bin/driver" scripts/windows/driver.c -ldl
x86_64-w64-mingw32-gcc "${cflags[@]}" -o "$work/bin/driver.exe" scripts/windows/driver.c
# Test-only: wine 8 has no bcryptprimitives.dll (Rust's std imports ProcessPrng from it).
# Beside driver.exe, the loader finds it when the FMU's DLL is loaded; never in an FMU.
x86_64-w64-mingw32-gcc "${cflags[@]}" -shared -o "$work/bin/bcryptprimitives.dll" \
  scripts/windows/bcryptprimitives.c -ladvapi32

# Extract FMU $1 into directory $2.
extract() {
  python3 -c 'import sys, zipfile; zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2])' "$1" "$2"
}
# md XML QUERY...: the instantiation token ("token"), the value references of variables
# ("vr NAME..."), or the muscle names of a set ("muscles": every <muscle>.tendonForce).
md() {
  python3 - "$@" <<'PY'
import sys
import xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
query = sys.argv[2]
names = {v.get("name"): v.get("valueReference")
         for v in root.find("ModelVariables") if v.get("name")}
if query == "token":
    print(root.get("guid") or root.get("instantiationToken"))
elif query == "vr":
    print(",".join(names[n] for n in sys.argv[3:]))
elif query == "muscles":
    print(" ".join(n[: -len(".tendonForce")] for n in names if n.endswith(".tendonForce")))
PY
}

# 2. Export tables: every fmi2*/fmi3* function of the .so is exported by the DLL.
missing_total=0
for fmi in 2 3; do
  if [ "$fmi" = 2 ]; then lin=linux64 win=win64; else lin=x86_64-linux win=x86_64-windows; fi
  for id in HillMuscle Limb HangingLoad Gait10dof18musc; do
    dir="$work/$id-fmi$fmi"
    extract "$fmus/fmi$fmi/$id.fmu" "$dir"
    so="$dir/binaries/$lin/$id.so"
    dll="$dir/binaries/$win/$id.dll"
    [ -f "$dll" ] || fail "$id.fmu (FMI $fmi) has no binaries/$win/$id.dll"
    [ -f "$so" ] || fail "$id.fmu (FMI $fmi) has no binaries/$lin/$id.so"
    nm -D --defined-only "$so" | awk '$NF ~ /^fmi[23]/ {print $NF}' | sort -u >"$dir/so-exports.txt"
    [ -s "$dir/so-exports.txt" ] || fail "$so: nm -D finds no fmi2*/fmi3* function"
    x86_64-w64-mingw32-objdump -p "$dll" |
      awk '/^\[Ordinal\/Name Pointer\] Table/ {f = 1; next}
           f && /^[[:space:]]*\[ *[0-9]+\]/ {print $NF; next}
           f {f = 0}' | sort -u >"$dir/dll-exports.txt"
    missing=$(comm -23 "$dir/so-exports.txt" "$dir/dll-exports.txt")
    n_so=$(wc -l <"$dir/so-exports.txt")
    n_dll=$(wc -l <"$dir/dll-exports.txt")
    if [ -n "$missing" ]; then
      echo "70-windows: $id FMI $fmi: the DLL lacks $(echo "$missing" | wc -l) of the .so's $n_so fmi* exports:" >&2
      echo "$missing" | sed 's/^/  /' >&2
      missing_total=$((missing_total + 1))
    else
      echo "70-windows: $id FMI $fmi: exports ok (.so $n_so fmi2*/fmi3*, DLL $n_dll exports," \
        "$(stat -c %s "$dll") bytes)"
    fi
  done
done
[ "$missing_total" = 0 ] || fail "$missing_total DLL(s) miss exports of their .so (listed above)"

# 3. The same runs on Linux (.so) and under wine (.dll).
export WINEPREFIX=$root/target/windows/wineprefix WINEDEBUG=-all WINEDLLOVERRIDES="mscoree,mshtml="
unset DISPLAY WAYLAND_DISPLAY
if command -v wine >/dev/null 2>&1; then wine=wine; else wine=/usr/lib/wine/wine64; fi
if [ ! -f "$WINEPREFIX/system.reg" ]; then
  timeout 400 "$wine" wineboot --init >target/windows-wineboot.log 2>&1 || {
    cat target/windows-wineboot.log >&2
    fail "wineboot --init (WINEPREFIX=$WINEPREFIX)"
  }
  elapsed "wine prefix created"
fi

# The Windows path of a path relative to the repository (wine maps / to Z:).
winpath() {
  local p="$root/$1"
  echo "Z:${p//\//\\}"
}

# compare NAME FMI ID DRIVER-ARGS...: run both builds on FMU ID (FMI version FMI);
# DRIVER_MODE (2me:NX, 3me) runs Model Exchange instead of Co-Simulation.
compare() {
  local name=$1 fmi=$2 id=$3
  shift 3
  local mode=${DRIVER_MODE:-$fmi}
  local dir="$work/$id-fmi$fmi" lin win
  if [ "$fmi" = 2 ]; then lin=linux64 win=win64; else lin=x86_64-linux win=x86_64-windows; fi
  local token
  token=$(md "$dir/modelDescription.xml" token)
  "$work/bin/driver" "$mode" "$root/$dir/binaries/$lin/$id.so" "$token" "$@" \
    >"$work/$name.linux.txt" 2>"$work/$name.linux.err" || {
    cat "$work/$name.linux.err" >&2
    fail "$name: the Linux driver failed"
  }
  local wdll
  wdll=$(winpath "$dir/binaries/$win/$id.dll")
  timeout 400 "$wine" "$work/bin/driver.exe" "$mode" "$wdll" "$token" "$@" \
    >"$work/$name.wine.txt" 2>"$work/$name.wine.err" || {
    cat "$work/$name.wine.err" >&2
    fail "$name: the Windows driver under wine failed"
  }
  if cmp -s "$work/$name.linux.txt" "$work/$name.wine.txt"; then
    echo "70-windows: $name: wine (DLL) = Linux (.so), $(wc -l <"$work/$name.linux.txt") rows" \
      "x $(awk '{print NF; exit}' "$work/$name.linux.txt") columns, identical to the last digit"
  elif [ -n "${DRIVER_RTOL:-}" ] && awk -v rtol="$DRIVER_RTOL" -v name="$name" '
      # the largest difference per column, relative to the largest magnitude of the column
      FNR == NR { for (j = 1; j <= NF; j++) { a[FNR, j] = $j; m = ($j < 0 ? -$j : $j); if (m > mx[j]) mx[j] = m } rows = FNR; next }
      { for (j = 1; j <= NF; j++) { d = a[FNR, j] - $j; d = (d < 0 ? -d : d); if (d > 0) nd++; if (mx[j] > 0 && d / mx[j] > worst) worst = d / mx[j] } }
      END { printf "70-windows: %s: wine (DLL) vs Linux (.so), %d rows: %d values differ, largest %.2e of the column maximum (limit %s)\n", name, rows, nd, worst, rtol; exit !(worst <= rtol) }
    ' "$work/$name.linux.txt" "$work/$name.wine.txt"; then
    :
  else
    diff "$work/$name.linux.txt" "$work/$name.wine.txt" | head -20 >&2
    fail "$name: the wine output differs from the Linux output ($work/$name.{linux,wine}.txt)"
  fi
}

# HillMuscle, isometric twitch: h = 1 ms, 300 steps, activation 1 in steps 100..129;
# tendonSlackLength = 0.0615, totalLength = 0.1845; outputs tendonForce, muscleLength.
for fmi in 2 3; do
  xml="$work/HillMuscle-fmi$fmi/modelDescription.xml"
  compare "HillMuscle-fmi$fmi-twitch" "$fmi" HillMuscle 1e-3 300 100 130 \
    "$(md "$xml" vr activation)" "$(md "$xml" vr tendonForce muscleLength)" \
    "$(md "$xml" vr tendonSlackLength)=0.0615" "$(md "$xml" vr totalLength)=0.1845"
done
# The same twitch through Model Exchange: the driver's explicit Euler at 0.1 ms on the
# FMU's two states (SetTime, GetDerivatives, SetContinuousStates, CompletedIntegratorStep).
# Seen: 1 value of 6002 differs, by 1 ulp of exp in the tendon law (msvcrt's exp under
# wine is wine's, not glibc's; the Co-Simulation runs happen not to hit such an argument),
# so Model Exchange is held to 1e-13 of each column's maximum instead of identity.
for fmi in 2 3; do
  xml="$work/HillMuscle-fmi$fmi/modelDescription.xml"
  if [ "$fmi" = 2 ]; then mode=2me:2; else mode=3me; fi
  DRIVER_MODE=$mode DRIVER_RTOL=1e-13 compare "HillMuscle-fmi$fmi-me-twitch" "$fmi" HillMuscle 1e-4 3000 1000 1300 \
    "$(md "$xml" vr activation)" "$(md "$xml" vr tendonForce muscleLength)" \
    "$(md "$xml" vr tendonSlackLength)=0.0615" "$(md "$xml" vr totalLength)=0.1845"
done
# A refused instantiation (wrong token): NULL, and the FMU's error message reaches the
# driver's logger callback (variadic in FMI 2) the same on both platforms.
for fmi in 2 3; do
  if [ "$fmi" = 2 ]; then lin=linux64 win=win64; else lin=x86_64-linux win=x86_64-windows; fi
  dir="$work/HillMuscle-fmi$fmi"
  name="HillMuscle-fmi$fmi-wrong-token"
  if "$work/bin/driver" "$fmi" "$dir/binaries/$lin/HillMuscle.so" wrong 1e-3 1 0 0 3 10 \
    >/dev/null 2>"$work/$name.linux.err"; then
    fail "$name: the Linux driver accepted a wrong token"
  fi
  if timeout 400 "$wine" "$work/bin/driver.exe" "$fmi" \
    "$(winpath "$dir/binaries/$win/HillMuscle.dll")" wrong 1e-3 1 0 0 3 10 \
    >/dev/null 2>"$work/$name.wine.err"; then
    fail "$name: the Windows driver accepted a wrong token"
  fi
  grep -q "'wrong' does not match" "$work/$name.linux.err" ||
    fail "$name: no error message from the FMU ($work/$name.linux.err)"
  cmp -s "$work/$name.linux.err" "$work/$name.wine.err" || {
    diff "$work/$name.linux.err" "$work/$name.wine.err" >&2
    fail "$name: the log messages differ"
  }
  echo "70-windows: $name: refused on both, same log message: $(head -1 "$work/$name.wine.err")"
done
# Gait10dof18musc: its first muscle twitches (start values otherwise); outputs every
# muscle's tendon force, then the driven muscle's muscle length.
for fmi in 2 3; do
  xml="$work/Gait10dof18musc-fmi$fmi/modelDescription.xml"
  read -r -a muscles <<<"$(md "$xml" muscles)"
  [ ${#muscles[@]} -gt 0 ] || fail "Gait10dof18musc FMI $fmi: no <muscle>.tendonForce found"
  m=${muscles[0]}
  forces=$(md "$xml" vr "${muscles[@]/%/.tendonForce}")
  compare "Gait10dof18musc-fmi$fmi-$m" "$fmi" Gait10dof18musc 1e-3 200 50 80 \
    "$(md "$xml" vr "$m.activation")" "$forces,$(md "$xml" vr "$m.muscleLength")"
done
elapsed "ok"
