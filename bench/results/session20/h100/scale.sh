#!/usr/bin/env bash
# Device run of 2026-12-18 (issue 15's scale goal): scenes/scale/scale_1m.json baked to
# convergence (1e-3, 4 GiB row budget, as shipped) on the H100 first, then scale_100k and
# scale_300k, each whole bake under /usr/bin/time; at most about 9 minutes.
# Needs .device/gpu.tar.xz and .gl/*.deb (see ../../session18/h100/device_env.sh); carry .gl, .device.
# Output: $OUT/scale_summary.txt (one line per bake, written as each ends), $OUT/scale.tgz.
set -u
source bench/results/session18/h100/device_env.sh
S=$OUT/scale_summary.txt
cat $R/machine.txt >> $S
one() {  # scene time_limit
  local s=$1
  local T=""; [ -x /usr/bin/time ] && T="/usr/bin/time -v -o $R/$s.time"
  $T timeout $2 $B bake scenes/scale/$s.json --device gpu --snapshot-every 0 \
    --out $R/$s > $R/$s.log 2>&1
  echo "$s exit $? at $SECONDS s; $(grep -E 'Elapsed|Maximum resident' $R/$s.time 2>/dev/null | tr -s ' ' | tr '\n' ';')" >> $S
  python3 - $R/$s/run.json >> $S 2>&1 <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); t = r['timings']; st = t.get('stages', {}); x = r['result']
gpu = sum(st.get(k, 0) for k in ('cull_gpu_s', 'raster_gpu_s', 'accumulate_gpu_s', 'compact_gpu_s'))
print(' ', ' '.join(f"{k} {v:.3f}" for k, v in t.items() if isinstance(v, float)))
print(' ', ' '.join(f"{k} {v:.3f}" for k, v in st.items() if isinstance(v, float)))
print('  gpu %.3f busy %.3f' % (gpu, gpu / max(t['solve_s'], 1e-9)),
      ' '.join(f"{k} {x.get(k)}" for k in ('converged', 'unshot_fraction', 'shots', 'hemicubes', 'hemicubes_per_second',
               'triangles_drawn', 'triangles_unculled', 'matrix_peak_bytes', 'row_evictions', 'peak_host_bytes',
               'peak_device_bytes')))
PY
}
one scale_1m 400
tar czf $OUT/scale.tgz --exclude='*.exr' --exclude='*.glb' --exclude='*.ply' --exclude='state.bin' --exclude='render.bin' -C /tmp res
[ $SECONDS -lt 420 ] && one scale_100k 60
[ $SECONDS -lt 440 ] && one scale_300k 100
tar czf $OUT/scale.tgz --exclude='*.exr' --exclude='*.glb' --exclude='*.ply' --exclude='state.bin' --exclude='render.bin' -C /tmp res
cat $S
