#!/usr/bin/env bash
# Device run of 2026-12-18 (afternoon): the goals of issues 11, 13 and 15 that only a GPU can
# show, most needed first, in one call of at most about 9 minutes (each step has its own limit;
# a step is skipped once too little time is left):
#   1. the Cornell box as shipped and uniform, warm cache, 3 whole bakes each: total_s against
#      0.25 s (issue 15) and 0.5 s (issue 11), device busy against 70% (issue 15); then the
#      opt-in contact gather (reach 4, and with contact_sources 1), 2 bakes each;
#   2. Kernels.* and the raster tests on the NVIDIA driver (issue 13);
#   3. scenes/scale/scale_1m.json to convergence (1e-3, 4 GiB budget) against 60 s (issue 15);
#   4. the image-error sweep bench/experiments/image_error_cornell.json (issue 11);
#   5. the render techniques' frames per second and the lights' first shots (issue 13).
# The rest (rows in flight on/off, draws, fixed costs, the other scale scenes, occlusion
# culling) is in session19/h100/run.sh, session20/h100/scale.sh, session21/h100/occlusion.sh.
# Needs .device/gpu.tar.xz (bench/device_bundle.sh build .gpu radiosity tests/raster_tests
# tests/compute_tests) and .gl/*.deb; carry .gl and .device.
# Output: $OUT/summary.txt (written as each step ends), $OUT/res.tgz, $OUT/*.md.
set -u
source bench/results/session18/h100/device_env.sh
S=$OUT/summary.txt
cat $R/machine.txt >> $S
pack() { tar czf $OUT/res.tgz --exclude='*.exr' --exclude='*.glb' --exclude='*.ply' --exclude='state.bin' --exclude='render.bin' -C /tmp res; }
timings() {  # label run.json
  python3 - "$1" "$2" >> $S 2>&1 <<'PY'
import json, sys
r = json.load(open(sys.argv[2])); t = r['timings']; st = t.get('stages', {}); x = r['result']
gpu = sum(st.get(k, 0) for k in ('cull_gpu_s', 'raster_gpu_s', 'accumulate_gpu_s', 'compact_gpu_s'))
print(sys.argv[1], ' '.join('%s %.4f' % (k, v) for k, v in t.items() if isinstance(v, float)))
print('  ', ' '.join('%s %.4f' % (k, v) for k, v in st.items() if isinstance(v, float)))
print('   gpu %.4f busy %.3f' % (gpu, gpu / max(t['solve_s'], 1e-9)), ' '.join(f"{k} {x.get(k)}" for k in (
      'converged', 'unshot_fraction', 'shots', 'hemicubes', 'triangles_drawn', 'matrix_peak_bytes', 'row_evictions',
      'peak_host_bytes', 'peak_device_bytes', 'receivers_occluded')), r['device'].get('pipeline_cache'))
PY
}
$B bake scenes/cornell_box.json --device gpu --quiet --snapshot-every 0 --out $R/cornell_cold > /dev/null 2>&1
timings cornell_cold $R/cornell_cold/run.json
for i in 1 2 3; do for m in adaptive uniform; do
  timeout 30 $B bake scenes/cornell_box.json --device gpu --quiet --snapshot-every 0 --set solver.refinement=$m --out $R/cornell_$m > /dev/null 2>&1
  timings "cornell_$m $i" $R/cornell_$m/run.json
done; done
(cd $R && sha256sum cornell_adaptive/surfaces.csv cornell_adaptive/radiance.exr cornell_uniform/surfaces.csv) >> $S
echo "cornell done at $SECONDS s" >> $S; pack
# The strip's opt-in gather at contacts (session of 2026-12-18 evening): what it costs with the
# device machine's cores (16 against lavapipe's 2), 2 bakes each.
for i in 1 2; do for c in "solver.adaptive.contact_reach=4" "solver.adaptive.contact_reach=4 --set solver.adaptive.contact_sources=1"; do
  timeout 30 $B bake scenes/cornell_box.json --device gpu --quiet --snapshot-every 0 --set $c --out $R/cornell_contact > /dev/null 2>&1
  timings "contact $c $i" $R/cornell_contact/run.json
done; done
echo "contact done at $SECONDS s" >> $S
timeout 30 .gpu/bin/compute_tests --gtest_filter='Kernels.*' > $R/compute_tests.log 2>&1
echo "compute_tests exit $?: $(grep -E '^\[  (PASSED|FAILED)' $R/compute_tests.log | tr '\n' ' ')" >> $S
timeout 60 .gpu/bin/raster_tests --gtest_filter='Culling.*:Clusters.*:PatchDraw.*:RasterFlush.*:Occlusion*' > $R/raster_tests.log 2>&1
echo "raster_tests exit $? at $SECONDS s: $(grep -E '^\[  (PASSED|FAILED)|^\[  FAILED  \]' $R/raster_tests.log | tr '\n' ' ')" >> $S
T=""; [ -x /usr/bin/time ] && T="/usr/bin/time -v -o $R/scale_1m.time"
$T timeout 200 $B bake scenes/scale/scale_1m.json --device gpu --snapshot-every 0 --out $R/scale_1m > $R/scale_1m.log 2>&1
echo "scale_1m exit $? at $SECONDS s; $(grep -E 'Elapsed|Maximum resident' $R/scale_1m.time 2>/dev/null | tr -s ' ' | tr '\n' ';')" >> $S
timings scale_1m $R/scale_1m/run.json; tail -c 600 $R/scale_1m.log >> $S; pack
[ $SECONDS -lt 400 ] && timeout 110 $B bench bench/experiments/image_error_cornell.json --device gpu --out $R/image_error > $R/image_error.log 2>&1
echo "image_error exit $? at $SECONDS s" >> $S; cp $R/image_error/summary.md $OUT/image_error_summary.md 2>/dev/null; pack
[ $SECONDS -lt 440 ] && timeout 70 bench/render_techniques.sh --bin $B --device gpu --frames 300 $R/render_techniques.md > $R/render.log 2>&1
echo "render exit $? at $SECONDS s" >> $S; cp $R/render_techniques.md $OUT/ 2>/dev/null
[ $SECONDS -lt 500 ] && timeout 45 bench/lights_first_shot.sh --bin $B --device gpu --reps 3 > $R/lights.md 2>&1
echo "lights exit $? at $SECONDS s" >> $S; cp $R/lights.md $OUT/ 2>/dev/null; pack
cat $S
