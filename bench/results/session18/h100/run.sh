#!/usr/bin/env bash
# Device run of 2026-12-17, second session (issues 11, 13, 15), at most about 6 minutes on an
# H100, in order of need (each step has its own time limit; later steps are skipped past 250-340 s):
#   1. the render techniques' frames per second (issue 13's table);
#   2. the lights' first shots, item buffers against shadow rays (issue 13);
#   3. async.sh: Cornell adaptive and uniform, warm cache, rows in flight on/off (issue 15);
#   4. the image-error sweep bench/experiments/image_error_cornell.json (issue 11);
#   5. back-face cluster culling: thesis_sphere_torus, this build against the 4d5456a bundle
#      (.device/gpu_4d5456a.tar.xz, frustum culling only), alternating (issue 15 item 3);
#   6. Cornell cold / no pipeline cache, resume, lightmap.
# Needs .device/gpu.tar.xz (bench/device_bundle.sh build .gpu radiosity) and .gl/*.deb; carry both.
# Output: $OUT/res.tgz (everything), $OUT/async.txt, $OUT/summary.txt.
set -u
source bench/results/session18/h100/device_env.sh
S=$OUT/summary.txt
timeout 100 bench/render_techniques.sh --bin $B --device gpu --frames 300 $R/render_techniques.md > $R/render.log 2>&1
echo "render exit $? at $SECONDS s" >> $S
timeout 45 bench/lights_first_shot.sh --bin $B --device gpu --reps 3 > $R/lights.md 2>&1
echo "lights exit $? at $SECONDS s" >> $S
timeout 90 bash bench/results/session18/h100/async.sh > /dev/null 2>&1; echo "async done at $SECONDS s" >> $S
[ $SECONDS -lt 250 ] && timeout 110 $B bench bench/experiments/image_error_cornell.json --device gpu --out $R/image_error > $R/image_error.log 2>&1
echo "image_error exit $? at $SECONDS s" >> $S
tar czf $OUT/res.tgz -C /tmp res
if [ $SECONDS -lt 330 ]; then
  mkdir -p /tmp/old && tar xJf .device/gpu_4d5456a.tar.xz -C /tmp/old
  for i in 1 2 3; do for v in new old; do
    if [ $v = new ]; then d=$PWD/.gpu; else d=/tmp/old/.gpu; fi
    LD_LIBRARY_PATH=$d/lib $d/bin/radiosity bake scenes/thesis_sphere_torus.json --device gpu --quiet --snapshot-every 0 --out /tmp/cull_$v > /dev/null 2>&1
    python3 -c "
import json; r=json.load(open('/tmp/cull_$v/run.json')); t=r['timings']; s=t['stages']; x=r['result']
print('cull $v', 'solve_s %.4f' % t['solve_s'], 'total_s %.4f' % t['total_s'], 'raster_gpu_s %.4f' % s.get('raster_gpu_s',0), 'cull_gpu_s %.4f' % s.get('cull_gpu_s',0), 'drawn/face %.0f' % (x['triangles_drawn']/max(1,5*x['hemicubes'])), 'hemicubes', x['hemicubes'])" >> $S 2>&1
  done; done
  cmp /tmp/cull_new/surfaces.csv /tmp/cull_old/surfaces.csv >> $S 2>&1 && echo "thesis_sphere_torus surfaces.csv identical new/old" >> $S
fi
if [ $SECONDS -lt 340 ]; then B=$B S=$S bash bench/results/session18/h100/fixed_costs.sh; fi
cp $R/render_techniques.md $R/lights.md $OUT/ 2>/dev/null
cat $S $OUT/async.txt
