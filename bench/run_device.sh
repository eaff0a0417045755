#!/usr/bin/env bash
# Runs every shipped experiment (bench/experiments/*.json) into OUT_DIR/<experiment>/, on a GPU
# by default, and records the device and the date beside them:
#   bench/run_device.sh [--device auto|cpu|gpu|N] [--bin RADIOSITY] [--only NAME ...] OUT_DIR
#   bench/run_device.sh --replot [--bin RADIOSITY] OUT_DIR    # redraw plots + summaries here
# Where gnuplot is missing (a bare GPU machine), the runs still write results.csv/json and the
# plot scripts; fetch OUT_DIR and redraw with --replot where gnuplot is installed.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
device=gpu bin="" replot=0 only=()
while [ $# -gt 1 ]; do
  case "$1" in
    --device) device=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --only) only+=("$2"); shift 2 ;;
    --replot) replot=1; shift ;;
    *) echo "run_device.sh: unknown flag $1" >&2; exit 2 ;;
  esac
done
out=${1:?usage: bench/run_device.sh [--device D] [--bin RADIOSITY] [--only NAME] [--replot] OUT_DIR}
if [ -z "$bin" ]; then
  for b in "$here/../build/radiosity" "$here/../build-bench/radiosity"; do [ -x "$b" ] && bin=$b && break; done
fi
[ -x "$bin" ] || { echo "run_device.sh: no radiosity binary (pass --bin)" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
# From the repository root, so results.json records the commands as a person would type them.
cd "$here/.."
case "$out" in "$PWD"/*) out=${out#"$PWD"/} ;; esac
# Cheapest first, so a cut-off session still leaves whole experiments behind.
order=(error_vs_time_analytic error_vs_time_perpendicular samples_analytic thesis_resolution thesis_workload
       thesis_complexity culling samples_cornell error_vs_time_cornell)
[ ${#only[@]} -gt 0 ] && order=("${only[@]}")
status=0
if [ $replot = 0 ]; then
  {
    echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "host: $(hostname)"
    echo "binary: $bin ($("$bin" --version))"
    echo "device flag: --device $device"
    command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader
    echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
  } > "$out/machine.txt"
fi
for name in "${order[@]}"; do
  exp="bench/experiments/$name.json"
  [ -f "$exp" ] || { echo "run_device.sh: no experiment $exp" >&2; status=2; continue; }
  if [ $replot = 1 ]; then
    [ -f "$out/$name/results.json" ] || continue
    "$bin" bench "$exp" --replot --out "$out/$name" || status=1
  else
    echo "== $name ($(date -u +%H:%M:%S))" >&2
    start=$(date +%s)
    "$bin" bench "$exp" --device "$device" --out "$out/$name" 2> >(tee "$out/$name.log" >&2) || status=1
    echo "   $name: $(( $(date +%s) - start )) s" >&2
  fi
done
exit $status
