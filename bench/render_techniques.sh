#!/usr/bin/env bash
# Frames per second of every `radiosity render` technique x variant (issue 13), at 512 x 512 and
# 1920 x 1080, on one device, as a Markdown table on stdout (and OUT.md when given):
#   bench/render_techniques.sh [--bin RADIOSITY] [--device auto|cpu|gpu|N] [--frames N] [--bake DIR] [OUT.md]
# Bakes scenes/cornell_box_specular.json first (into out/render_bench/bake) unless --bake names
# a bake directory. Each cell: one image drawn (the warm-up), then N frames each recorded,
# submitted and waited for, no supersampling, no readback: frames per second of the wall clock,
# and in brackets the device's milliseconds between timestamps around the draw
# (`radiosity render --frames`). The technique's lighting per vertex (Gouraud) or per pixel.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin="$here/../build/radiosity" device=auto frames=60 bake="" out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --device) device=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --bake) bake=$2; shift 2 ;;
    -*) echo "render_techniques.sh: unknown flag $1" >&2; exit 2 ;;
    *) out=$1; shift ;;
  esac
done
[ -x "$bin" ] || { echo "render_techniques.sh: no radiosity binary at $bin (pass --bin)" >&2; exit 2; }
if [ -z "$bake" ]; then
  bake=out/render_bench/bake
  "$bin" bake "$here/../scenes/cornell_box_specular.json" --device "$device" --quiet --out "$bake" >/dev/null
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
fps() {  # technique variant size -> frames per second, from the command's summary line
  "$bin" render "$bake" --technique "$1" "$2" --size "$3" --supersample 1 --frames "$frames" \
    --device "$device" --quiet --out "$scratch" |
    sed -n -e 's/.*: \([0-9.]*\) frames\/s.*, \([0-9.]*\) ms of it drawing.*/\1 (\2 ms)/p' \
      -e 't' -e 's/.*: \([0-9.]*\) frames\/s.*/\1/p'
}
devname=$("$bin" render "$bake" --technique R --size 8x8 --supersample 1 --frames 1 --device "$device" --quiet \
  --out "$scratch" | sed -n 's/.* on \(.*\)$/\1/p')
table="Frames per second (device ms a frame) of \`radiosity render\` on $devname, $(date -u '+%Y-%m-%d %H:%M UTC'), $frames frames a cell,
scene \`scenes/cornell_box_specular.json\` ($(stat -c %s "$bake/render.bin") bytes of render.bin).

| technique | variant | 512 x 512 | 1920 x 1080 |
|-----------|---------|----------:|------------:|"
for t in C CA CAD CAS CADS R RS; do
  for v in --per-vertex --per-pixel; do
    [ "$t" = R ] && [ "$v" = --per-pixel ] && continue  # R interpolates the solution; nothing is lit
    table+=$'\n'"| $t | ${v#--} | $(fps "$t" "$v" 512x512) | $(fps "$t" "$v" 1920x1080) |"
  done
done
echo "$table"
[ -z "$out" ] || echo "$table" > "$out"
