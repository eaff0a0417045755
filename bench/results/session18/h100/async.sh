#!/usr/bin/env bash
# Device run for issue 15 items 1-2 (rows in flight, device start beside load and mesh), about
# a minute on an H100: the Cornell box as shipped and uniform, warm pipeline cache, 5 bakes each
# with the overlap on and off (RADIOSITY_OVERLAP=0), alternating after one warm-up, and 3 each at
# 2 and 8 slices; prints the timings of every run.json and checks that on and off wrote the same
# files.
# As session17/h100/run.sh: a bundle from bench/device_bundle.sh in .device/gpu.tar.xz, Debian's
# libvulkan1 and glvnd in .gl/, the NVIDIA ICD. Output: $OUT/async.txt (also printed).
set -u
source bench/results/session18/h100/device_env.sh
T=$OUT/async.txt
cp $R/machine.txt $T
row() {  # label run.json
  python3 - "$1" "$2" >> $T <<'PY' 2>/dev/null || echo "$1 (no run.json)" >> $T
import json, sys
r = json.load(open(sys.argv[2])); t = r['timings']; st = t.get('stages', {})
gpu = sum(st.get(k, 0) for k in ('cull_gpu_s', 'raster_gpu_s', 'accumulate_gpu_s', 'compact_gpu_s'))
keys = ('total_s', 'device_start_s', 'device_s', 'load_s', 'mesh_s', 'source_setup_s', 'solve_s', 'rows_s',
        'row_making_s', 'shooting_s', 'refine_s', 'render_view_s', 'write_s')
print(sys.argv[1], 'overlap', r['settings'].get('overlap'), ' '.join(f"{k} {t.get(k, 0):.4f}" for k in keys),
      f"gpu {gpu:.4f} gpu_busy {gpu / t['solve_s']:.3f}", f"device_wait {st.get('device_wait_s', 0):.4f}",
      f"readback_cpu {st.get('readback_cpu_s', 0):.4f}", f"near_field {st.get('near_field_raycast_s', 0):.4f}",
      f"direct {st.get('direct_raycast_s', 0):.4f}", 'shots', r['result']['shots'], 'hemicubes', r['result']['hemicubes'])
PY
}
c=scenes/cornell_box.json
bake() { $B bake $c --device gpu --quiet --snapshot-every 0 "$@" > /dev/null 2>&1; }
bake --out /tmp/warmup  # fills the pipeline cache
for i in 1 2 3 4 5; do
  bake --out /tmp/on; row adaptive_on /tmp/on/run.json
  RADIOSITY_OVERLAP=0 bake --out /tmp/off; row adaptive_off /tmp/off/run.json
done
for i in 1 2 3 4 5; do
  bake --out /tmp/uon --set solver.refinement=uniform; row uniform_on /tmp/uon/run.json
  RADIOSITY_OVERLAP=0 bake --out /tmp/uoff --set solver.refinement=uniform; row uniform_off /tmp/uoff/run.json
done
for i in 1 2 3; do  # slices of a batch after the shooter's row (4 by default)
  RADIOSITY_OVERLAP=2 bake --out /tmp/s2; row adaptive_slices2 /tmp/s2/run.json
  RADIOSITY_OVERLAP=8 bake --out /tmp/s8; row adaptive_slices8 /tmp/s8/run.json
done
cmp -s /tmp/s2/surfaces.csv /tmp/off/surfaces.csv && cmp -s /tmp/s8/surfaces.csv /tmp/off/surfaces.csv &&
  echo "slices 2 and 8: surfaces.csv identical to off" >> $T || echo "slices 2 or 8: surfaces.csv DIFFERS" >> $T
for f in surfaces.csv radiance.exr preview.png baked.ply render.bin; do
  cmp -s /tmp/on/$f /tmp/off/$f && echo "adaptive $f identical on/off" >> $T || echo "adaptive $f DIFFERS on/off" >> $T
  cmp -s /tmp/uon/$f /tmp/uoff/$f && echo "uniform $f identical on/off" >> $T || echo "uniform $f DIFFERS on/off" >> $T
done
(cd /tmp/on && sha256sum surfaces.csv radiance.exr preview.png; cd /tmp/uon && sha256sum surfaces.csv radiance.exr preview.png) >> $T
cp /tmp/on/run.json $OUT/cornell_on_run.json; cp /tmp/off/run.json $OUT/cornell_off_run.json
cat $T
