#!/usr/bin/env bash
# Device run of 2026-12-17 (issues 11, 13, 14, 15), part A (about 5 minutes on an H100):
#   Cornell box as shipped: cold, warm and disabled pipeline cache; uniform; snapshots on/off;
#   resume 1e-3 -> 1e-4 against a straight 1e-4; a lightmap bake; the image-error sweep
#   (bench/experiments/image_error_cornell.json); the render techniques' frames per second.
# Part B (run.sh scale): the scale sweep, cut off at 8 minutes.
# As bench/results/adaptive/h100/run.sh: a bundle from bench/device_bundle.sh in
# .device/gpu.tar.xz, Debian's libvulkan1 and glvnd in .gl/, the NVIDIA ICD.
set -u
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
tar xJf .device/gpu.tar.xz
export LD_LIBRARY_PATH=$PWD/.gpu/lib VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
B=$PWD/.gpu/bin/radiosity
R=/tmp/res; mkdir -p $R
{ nvidia-smi --query-gpu=name,driver_version --format=csv,noheader; nproc; date -u; $B --version; } > $R/machine.txt 2>&1
row() {  # label run.json
  python3 - "$1" "$2" >> $R/timings.txt <<'PY' 2>/dev/null || echo "$1 (no run.json)" >> $R/timings.txt
import json, sys
r = json.load(open(sys.argv[2])); t = r['timings']; st = t.get('stages', {})
gpu = sum(st.get(k, 0) for k in ('cull_gpu_s', 'raster_gpu_s', 'accumulate_gpu_s', 'compact_gpu_s'))
print(sys.argv[1], 'cache', r['device'].get('pipeline_cache'),
      ' '.join(f"{k} {round(v, 4)}" for k, v in t.items() if k.endswith('_s')), 'gpu', round(gpu, 4),
      'gpu_busy', round(gpu / t['solve_s'], 3) if t.get('solve_s') else None,
      'shots', r['result']['shots'], 'peak_host_MiB', r['result'].get('peak_host_bytes', 0) >> 20,
      'peak_device_MiB', r['result'].get('peak_device_bytes', 0) >> 20, 'snapshots', r.get('display', {}).get('snapshots'))
PY
}
if [ "${1:-}" = scale ]; then
  timeout 480 $B bench bench/experiments/scale.json --device gpu --out $R/scale > $R/scale.log 2>&1
  echo "bench exit $?" >> $R/scale.log
  tar czf $OUT/scale_h100.tgz -C /tmp res; ls -la $OUT; exit 0
fi
export XDG_CACHE_HOME=/tmp/xdg; rm -rf $XDG_CACHE_HOME
c=scenes/cornell_box.json
$B bake $c --device gpu --out /tmp/c --quiet --snapshot-every 0 > /dev/null 2>&1; row cold /tmp/c/run.json
for i in 1 2 3 4 5; do $B bake $c --device gpu --out /tmp/c --quiet --snapshot-every 0 > /dev/null 2>&1; row warm /tmp/c/run.json; done
for i in 1 2; do RADIOSITY_PIPELINE_CACHE=0 $B bake $c --device gpu --out /tmp/c --quiet --snapshot-every 0 > /dev/null 2>&1; row cache_off /tmp/c/run.json; done
for i in 1 2 3; do $B bake $c --device gpu --out /tmp/u --quiet --snapshot-every 0 --set solver.refinement=uniform > /dev/null 2>&1; row uniform_warm /tmp/u/run.json; done
for i in 1 2; do $B bake $c --device gpu --out /tmp/s --quiet --snapshot-every 0.05 > /dev/null 2>&1; row snapshots_0.05s /tmp/s/run.json; done
sha256sum /tmp/c/surfaces.csv /tmp/c/radiance.exr /tmp/c/preview.png /tmp/u/surfaces.csv /tmp/u/radiance.exr /tmp/u/preview.png > $R/sha256.txt
# resume: 1e-3 then --resume to 1e-4, against a straight 1e-4
$B bake $c --device gpu --out /tmp/r --quiet > /dev/null 2>&1
$B bake $c --device gpu --out /tmp/r --quiet --resume /tmp/r --tolerance 1e-4 > /dev/null 2>&1; row resumed_1e-4 /tmp/r/run.json
$B bake $c --device gpu --out /tmp/st --quiet --tolerance 1e-4 > /dev/null 2>&1; row straight_1e-4 /tmp/st/run.json
cmp /tmp/r/surfaces.csv /tmp/st/surfaces.csv >> $R/timings.txt 2>&1 && echo "resume surfaces.csv identical to straight" >> $R/timings.txt
$B bake $c --device gpu --out /tmp/l --quiet --lightmap > /dev/null 2>&1; row lightmap /tmp/l/run.json
$B bake $c --device gpu --out /tmp/d --quiet --debug-view leaks > /dev/null 2>&1; row debug_leaks /tmp/d/run.json
cp /tmp/c/run.json $R/cornell_run.json
timeout 200 $B bench bench/experiments/image_error_cornell.json --device gpu --out $R/image_error > $R/image_error.log 2>&1
echo "bench exit $?" >> $R/image_error.log
timeout 150 bench/render_techniques.sh --bin $B --device gpu --frames 300 $R/render_techniques.md > $R/render.log 2>&1
echo "render exit $?" >> $R/render.log
timeout 60 bench/lights_first_shot.sh --bin $B --device gpu --reps 3 > $R/lights.md 2>&1
timeout 60 bench/lights_first_shot.sh --bin $B --device gpu --reps 3 --resolution 2048 > $R/lights_2048.md 2>&1
tar czf $OUT/h100.tgz -C /tmp res
ls -la $OUT
