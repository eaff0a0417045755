#!/usr/bin/env bash
# Device run of 2026-12-18 (issues 11, 13, 15), at most about 7 minutes on an H100, in order of
# need (each step has its own time limit; later steps are skipped past 260-380 s):
#   1. raster_tests Culling.*, Clusters.* and PatchDraw.* on the NVIDIA driver (merged runs,
#      indexed draws, patches drawn whole: the 2e-3 bound on differing pixels);
#   2. the render techniques' frames per second (issue 13's table);
#   3. the lights' first shots, item buffers against shadow rays (issue 13);
#   4. async.sh: Cornell adaptive and uniform, warm cache, rows in flight on/off (issue 15);
#   5. draws: Cornell and thesis_sphere_torus, this build against 0294412 (before merged runs,
#      indexed triangles and no gl_ViewportIndex) and 4d5456a (before back-face culling),
#      alternating, and this build with solver.hemicube_patch_draw=false ("off"), with sha256 of
#      the outputs (issue 15 item 3);
#   6. the image-error sweep bench/experiments/image_error_cornell.json (issue 11);
#   7. Cornell cold / no pipeline cache, resume, lightmap.
# Needs .device/gpu.tar.xz (bench/device_bundle.sh build .gpu radiosity tests/raster_tests),
# .device/gpu_0294412.tar.xz, .device/gpu_4d5456a.tar.xz and .gl/*.deb; carry .gl and .device.
# Output: $OUT/res.tgz (everything), $OUT/summary.txt, $OUT/async.txt.
set -u
source bench/results/session18/h100/device_env.sh
S=$OUT/summary.txt
cat $R/machine.txt >> $S
timeout 30 .gpu/bin/compute_tests --gtest_filter='Kernels.*' > $R/compute_tests.log 2>&1; echo "compute_tests exit $?: $(grep -E '^\[  (PASSED|FAILED)' $R/compute_tests.log | tr '\n' ' ')" >> $S
timeout 60 .gpu/bin/raster_tests --gtest_filter='Culling.*:Clusters.*:PatchDraw.*' > $R/raster_tests.log 2>&1
echo "raster_tests exit $? at $SECONDS s: $(grep -E '^\[  (PASSED|FAILED)' $R/raster_tests.log | tr '\n' ' ')" >> $S
# The Cornell box as shipped and uniform, warm pipeline cache, 3 whole bakes each (issues 11, 15).
$B bake scenes/cornell_box.json --device gpu --quiet --snapshot-every 0 --out /tmp/q_warm > /dev/null 2>&1
for i in 1 2 3; do for m in adaptive uniform; do
  timeout 30 $B bake scenes/cornell_box.json --device gpu --quiet --snapshot-every 0 --set solver.refinement=$m --out /tmp/q_$m > /dev/null 2>&1
  python3 -c "
import json; r=json.load(open('/tmp/q_$m/run.json')); t=r['timings']; s=t['stages']
g=sum(s.get(k,0) for k in ('cull_gpu_s','raster_gpu_s','accumulate_gpu_s','compact_gpu_s'))
print('quick $m', ' '.join('%s %.4f'%(k,t.get(k,0)) for k in ('total_s','device_start_s','solve_s','rows_s','shooting_s','refine_s','render_view_s','write_s')), 'gpu %.4f busy %.3f'%(g,g/t['solve_s']))" >> $S 2>&1
done; done
echo "quick done at $SECONDS s" >> $S
timeout 100 bench/render_techniques.sh --bin $B --device gpu --frames 300 $R/render_techniques.md > $R/render.log 2>&1
echo "render exit $? at $SECONDS s" >> $S; cp $R/render_techniques.md $OUT/ 2>/dev/null
timeout 45 bench/lights_first_shot.sh --bin $B --device gpu --reps 3 > $R/lights.md 2>&1
echo "lights exit $? at $SECONDS s" >> $S; cp $R/lights.md $OUT/ 2>/dev/null
timeout 90 bash bench/results/session18/h100/async.sh > /dev/null 2>&1; echo "async done at $SECONDS s" >> $S
tar czf $OUT/res.tgz -C /tmp res
if [ $SECONDS -lt 260 ]; then
  old=""; for v in 0294412 4d5456a; do  # the older bundles where this checkout has them
    [ -f .device/gpu_$v.tar.xz ] && mkdir -p /tmp/b$v && tar xJf .device/gpu_$v.tar.xz -C /tmp/b$v && old="$old $v"
  done
  for i in 1 2 3; do for v in new off $old; do for s in cornell_box thesis_sphere_torus; do
    [ $v = 4d5456a ] && [ $s = cornell_box ] && continue
    x=""; if [ $v = new ] || [ $v = off ]; then d=$PWD/.gpu; else d=/tmp/b$v/.gpu; fi
    [ $v = off ] && x="--set solver.hemicube_patch_draw=false"
    LD_LIBRARY_PATH=$d/lib timeout 30 $d/bin/radiosity bake scenes/$s.json --device gpu --quiet --snapshot-every 0 $x --out /tmp/d_${v}_$s > /dev/null 2>&1
    python3 -c "
import json; r=json.load(open('/tmp/d_${v}_$s/run.json')); t=r['timings']; s=t['stages']; x=r['result']
print('draws $v $s', 'total_s %.4f' % t['total_s'], 'solve_s %.4f' % t['solve_s'], 'raster_gpu_s %.4f' % s.get('raster_gpu_s',0), 'cull_gpu_s %.4f' % s.get('cull_gpu_s',0), 'drawn/face %.0f' % (x['triangles_drawn']/max(1,5*x['hemicubes'])), 'draw_commands', x.get('draw_commands'), 'hemicubes', x['hemicubes'])" >> $S 2>&1
  done; done; done
  for s in cornell_box thesis_sphere_torus; do (cd /tmp && sha256sum d_*_$s/surfaces.csv d_*_$s/radiance.exr d_*_$s/preview.png) >> $S 2>&1; done
  echo "draws done at $SECONDS s" >> $S
fi
[ $SECONDS -lt 300 ] && timeout 110 $B bench bench/experiments/image_error_cornell.json --device gpu --out $R/image_error > $R/image_error.log 2>&1
echo "image_error exit $? at $SECONDS s" >> $S
tar czf $OUT/res.tgz -C /tmp res
if [ $SECONDS -lt 380 ]; then B=$B S=$S bash bench/results/session18/h100/fixed_costs.sh; fi
cat $S $OUT/async.txt
