#!/usr/bin/env bash
# The lights' first shots (issue 13 item 1): item buffers (solver.light_method "raster") against
# shadow rays ("raycast"), on one device, as a Markdown table on stdout:
#   bench/lights_first_shot.sh [--bin RADIOSITY] [--device auto|cpu|gpu|N] [--resolution R] [--reps N]
# Bakes scenes/cornell_box_point_light.json and scenes/window_sun.json (uniform refinement: the
# first shot does not depend on it) with each method, N times (the first warms the pipeline
# cache), and reports run.json lights.seconds (the fastest), received_power and the views drawn.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin="$here/../build/radiosity" device=auto resolution=512 reps=2
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --device) device=$2; shift 2 ;;
    --resolution) resolution=$2; shift 2 ;;
    --reps) reps=$2; shift 2 ;;
    *) echo "lights_first_shot.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -x "$bin" ] || { echo "lights_first_shot.sh: no radiosity binary at $bin (pass --bin)" >&2; exit 2; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
echo "| scene | method | light_resolution | views | first shot (s) | received power (W) | device |"
echo "|---|---|---|---|---|---|---|"
for scene in cornell_box_point_light window_sun; do
  for method in raster raycast; do
    best=""
    for ((k = 0; k < reps; ++k)); do
      "$bin" bake "$here/../scenes/$scene.json" --device "$device" --quiet --out "$scratch/$scene-$method" \
        --set solver.refinement='"uniform"' --set solver.light_method="\"$method\"" \
        --set solver.light_resolution="$resolution" >/dev/null
      s=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['lights']['seconds'])" "$scratch/$scene-$method/run.json")
      best=$(python3 -c "import sys; a=sys.argv[1:]; print(min(float(x) for x in a if x))" $best $s)
    done
    python3 - "$scratch/$scene-$method/run.json" "$scene" "$method" "$best" <<'PY'
import json, sys
run = json.load(open(sys.argv[1]))
l = run["lights"]
print(f"| {sys.argv[2]} | {sys.argv[3]} | {l.get('resolution', '-')} | {l.get('views', '-')} | {float(sys.argv[4]):.4f} | "
      f"{l['received_power']:.1f} | {run['device']['name']} |")
PY
  done
done
