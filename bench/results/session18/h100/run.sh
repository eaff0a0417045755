#!/usr/bin/env bash
# Device run of 2026-12-17, second session (issues 11, 13, 15), about 7 minutes on an H100:
#   1. async.sh: rows in flight on/off, adaptive and uniform Cornell (issue 15 item 2);
#   2. back-face cluster culling: thesis_sphere_torus, this build against the 4d5456a bundle
#      (.device/gpu_4d5456a.tar.xz, frustum culling only), 3 bakes each, alternating (item 3);
#   3. ../../session17/h100/run.sh part A: Cornell cold/warm/no pipeline cache, uniform,
#      snapshots, resume, lightmap, debug view, the image-error sweep, the render techniques'
#      frames per second, the lights' first shots.
# Needs .device/gpu.tar.xz (bench/device_bundle.sh build .gpu radiosity), .gl/*.deb; carry both.
set -u
bash bench/results/session18/h100/async.sh > /dev/null 2>&1
mkdir -p /tmp/old && tar xJf .device/gpu_4d5456a.tar.xz -C /tmp/old
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig; tar xJf .device/gpu.tar.xz
export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json XDG_CACHE_HOME=/tmp/xdg
C=$OUT/cull.txt
for i in 1 2 3; do
  for v in new old; do
    if [ $v = new ]; then d=$PWD/.gpu; else d=/tmp/old/.gpu; fi
    LD_LIBRARY_PATH=$d/lib $d/bin/radiosity bake scenes/thesis_sphere_torus.json --device gpu --quiet --snapshot-every 0 --out /tmp/cull_$v > /dev/null 2>&1
    python3 -c "
import json,sys; r=json.load(open('/tmp/cull_$v/run.json')); t=r['timings']; s=t['stages']; x=r['result']
print('$v', 'solve_s %.4f' % t['solve_s'], 'total_s %.4f' % t['total_s'], 'raster_gpu_s %.4f' % s.get('raster_gpu_s',0), 'cull_gpu_s %.4f' % s.get('cull_gpu_s',0), 'drawn/face %.0f' % (x['triangles_drawn']/max(1,5*x['hemicubes'])), 'hemicubes', x['hemicubes'])" >> $C 2>&1
  done
done
cmp /tmp/cull_new/surfaces.csv /tmp/cull_old/surfaces.csv >> $C 2>&1 && echo "thesis_sphere_torus surfaces.csv identical new/old" >> $C
bash bench/results/session17/h100/run.sh
cat $OUT/async.txt $C
