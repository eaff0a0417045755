#!/usr/bin/env bash
# Device run for occlusion culling (solver.hemicube_occlusion_culling): the Cornell box twice each
# way, scale_300k on then off, then scale_1m on (its off baseline: session20/h100/scale.sh, a
# different machine: rerun it there for a same-machine figure), each whole bake under
# /usr/bin/time; at most about 9 minutes.
# Needs .device/gpu.tar.xz and .gl/*.deb (see ../../session18/h100/device_env.sh); carry .gl, .device.
# Output: $OUT/occlusion_summary.txt (one line per bake, written as each ends), $OUT/occlusion.tgz.
set -u
source bench/results/session18/h100/device_env.sh
S=$OUT/occlusion_summary.txt
cat $R/machine.txt >> $S
one() {  # scene on|off time_limit
  local s=$1 m=$2 n=${1##*/}_$2
  local T=""; [ -x /usr/bin/time ] && T="/usr/bin/time -v -o $R/$n.time"
  local on=true; [ $m = off ] && on=false
  $T timeout $3 $B bake scenes/$s.json --device gpu --snapshot-every 0 --quiet \
    --set solver.hemicube_occlusion_culling=$on --out $R/$n > $R/$n.log 2>&1
  echo "$n exit $? at $SECONDS s; $(grep -E 'Elapsed|Maximum resident' $R/$n.time 2>/dev/null | tr -s ' ' | tr '\n' ';')" >> $S
  python3 - $R/$n/run.json >> $S 2>&1 <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); t = r['timings']; st = t.get('stages', {}); x = r['result']
faces = 5 * max(x.get('hemicubes', 0), 1)
print('  total_s %.3f solve_s %.3f cull_gpu_s %.3f raster_gpu_s %.3f' % (t['total_s'], t['solve_s'],
      st.get('cull_gpu_s', 0), st.get('raster_gpu_s', 0)),
      'triangles per face %.0f' % (x['triangles_drawn'] / faces),
      ' '.join(f"{k} {x.get(k)}" for k in ('hemicubes', 'triangles_drawn', 'clusters_occluded', 'draw_commands',
                                          'converged', 'shots')))
PY
  sha256sum $R/$n/surfaces.csv | cut -c1-16 >> $S
}
for i in 1 2; do one cornell_box on 60; one cornell_box off 60; done
one scale/scale_300k on 100
one scale/scale_300k off 100
[ $SECONDS -lt 150 ] && one scale/scale_1m on 380
tar czf $OUT/occlusion.tgz --exclude='*.exr' --exclude='*.glb' --exclude='*.ply' --exclude='state.bin' --exclude='render.bin' -C /tmp res
cat $S
