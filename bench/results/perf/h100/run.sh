#!/usr/bin/env bash
# Device run for issue 15 (performance), about 8 minutes on an H100:
#   1. Cornell box as shipped: a cold pipeline cache (no file), then warm ones (the file the
#      first wrote), and the cache off (RADIOSITY_PIPELINE_CACHE=0), whole-bake timings.
#   2. The scale sweep (bench/experiments/scale.json: 1e5, 3e5, 1e6 triangles), cut off at
#      6 minutes; results.json is rewritten after every run, so what finished is kept.
# As bench/results/adaptive/h100/run.sh: a bundle from bench/device_bundle.sh in
# .device/gpu.tar.xz, Debian's libvulkan1 in .gl/, the NVIDIA ICD.
set -u
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
tar xJf .device/gpu.tar.xz
export LD_LIBRARY_PATH=$PWD/.gpu/lib VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
B=$PWD/.gpu/bin/radiosity
R=/tmp/res; mkdir -p $R
{ nvidia-smi --query-gpu=name,driver_version --format=csv,noheader; nproc; date -u; $B --version; } > $R/machine.txt 2>&1
row() {  # label run.json: one line of the timings that matter here
  python3 - "$1" "$2" >> $R/cornell_timings.txt <<'PY' 2>/dev/null || echo "$1 (no run.json)" >> $R/cornell_timings.txt
import json, sys
r = json.load(open(sys.argv[2])); t = r['timings']; s = t.get('stages', {})
gpu = sum(s.get(k, 0) for k in ('cull_gpu_s', 'raster_gpu_s', 'accumulate_gpu_s', 'compact_gpu_s'))
print(sys.argv[1], 'cache', r['device'].get('pipeline_cache'), 'total', round(t['total_s'], 4),
      'device', round(t['device_s'], 4), 'source_setup', round(t['source_setup_s'], 4), 'solve', round(t['solve_s'], 4),
      'render_view', round(t['render_view_s'], 4), 'write', round(t.get('write_s', 0), 4), 'gpu', round(gpu, 4),
      'gpu_busy', round(gpu / t['solve_s'], 3), 'peak_host_MiB', r['result']['peak_host_bytes'] >> 20,
      'peak_device_MiB', r['result']['peak_device_bytes'] >> 20)
PY
}
export XDG_CACHE_HOME=/tmp/xdg; rm -rf $XDG_CACHE_HOME
$B bake scenes/cornell_box.json --device gpu --out /tmp/c --quiet > /dev/null 2>&1; row cold /tmp/c/run.json
for i in 1 2 3 4 5; do $B bake scenes/cornell_box.json --device gpu --out /tmp/c --quiet > /dev/null 2>&1; row warm /tmp/c/run.json; done
for i in 1 2 3; do RADIOSITY_PIPELINE_CACHE=0 $B bake scenes/cornell_box.json --device gpu --out /tmp/c --quiet > /dev/null 2>&1; row off /tmp/c/run.json; done
for i in 1 2 3; do $B bake scenes/cornell_box.json --device gpu --out /tmp/u --quiet --set solver.refinement=uniform > /dev/null 2>&1; row uniform_warm /tmp/u/run.json; done
ls -la $XDG_CACHE_HOME/radiosity >> $R/cornell_timings.txt 2>&1
sha256sum /tmp/c/surfaces.csv /tmp/c/radiance.exr /tmp/c/preview.png /tmp/u/surfaces.csv /tmp/u/radiance.exr /tmp/u/preview.png > $R/sha256.txt
timeout 360 $B bench bench/experiments/scale.json --device gpu --out $R/scale > $R/scale.log 2>&1
echo "bench exit $?" >> $R/scale.log
tar czf $OUT/perf_h100.tgz -C /tmp res
ls -la $OUT
