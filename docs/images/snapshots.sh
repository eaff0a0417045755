#!/bin/sh
# Redraws docs/images/snapshots.png and convergence.png (README "Watching a bake"): bakes the
# Cornell box with a snapshot every 0.25 s, keeps a copy of each snapshot as it appears, and puts
# four of them (about 1/8, 1/4, 1/2 of the solve, and the final adaptive preview) side by side.
# Needs ImageMagick's montage (not a dependency of the baker). Run from the repository root.
set -eu
work=$(mktemp -d)
./build/radiosity bake scenes/cornell_box.json --quiet --snapshot-every 0.25 --set camera.width=256 \
  --set camera.height=256 --out "$work/out" >/dev/null &
bake=$!
n=0
last=""
while kill -0 $bake 2>/dev/null; do
  if [ -f "$work/out/preview.png" ] && [ ! -f "$work/out/run.json" ]; then
    sum=$(sha256sum "$work/out/preview.png" | cut -c1-16)
    if [ "$sum" != "$last" ]; then
      n=$((n + 1)); last=$sum
      cp "$work/out/preview.png" "$work/snap_$(printf %03d $n).png"
    fi
  fi
  sleep 0.05
done
wait $bake
count=$(ls "$work"/snap_*.png | wc -l)
pick() { ls "$work"/snap_*.png | sed -n "$1p"; }
a=$(pick $(( (count + 7) / 8 ))); b=$(pick $(( (count + 3) / 4 ))); c=$(pick $(( (count + 1) / 2 )))
montage "$a" "$b" "$c" "$work/out/preview.png" -tile 4x1 -geometry 180x180+4+0 -background white -depth 8 -strip docs/images/snapshots.png
cp "$work/out/convergence.png" docs/images/convergence.png
echo "$count snapshots; picked $(basename "$a") $(basename "$b") $(basename "$c") and the final preview"
rm -rf "$work"
