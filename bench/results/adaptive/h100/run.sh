#!/usr/bin/env bash
# Device run for issue 11: H100 bake timings (adaptive vs uniform), 256x256 images, and a
# long reference path-traced on the machine's 16 cores.
set -u
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
tar xJf .device/gpu.tar.xz
export LD_LIBRARY_PATH=$PWD/.gpu/lib VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
B=$PWD/.gpu/bin/radiosity
R=/tmp/res; mkdir -p $R
{ nvidia-smi --query-gpu=name,driver_version --format=csv,noheader; nproc; date -u; $B --version; } > $R/machine.txt 2>&1
sm="--set camera.width=256 --set camera.height=256"
# warm-up (pipeline compilation, clocks), then alternate adaptive and uniform
$B bake scenes/cornell_box.json --device gpu --out /tmp/w --quiet > /dev/null 2>&1
for i in 1 2 3 4 5; do
  for m in adaptive uniform; do
    $B bake scenes/cornell_box.json --device gpu --out /tmp/$m --quiet --set solver.refinement=$m > /dev/null 2>&1
    python3 - "$m" /tmp/$m/run.json >> $R/timings.txt <<'PY' 2>/dev/null || grep -o '"total_s": [0-9.]*' /tmp/$m/run.json >> $R/timings.txt
import json,sys; r=json.load(open(sys.argv[2])); t=r['timings']
print(sys.argv[1], 'total', round(t['total_s'],4), 'solve', round(t['solve_s'],4), 'refine', round(t.get('refine_s',0),4), 'device', r['device']['name'])
PY
  done
done
for es in 15 5; do for m in adaptive uniform; do
  $B bake scenes/cornell_box.json --device gpu --out /tmp/c_${m}_$es --quiet --element-size $es --set solver.refinement=$m $sm > /dev/null 2>&1
  cp /tmp/c_${m}_$es/radiance.exr $R/cornell_${m}_$es.exr; cp /tmp/c_${m}_$es/run.json $R/cornell_${m}_$es.json
done; done
( time timeout 330 $B reference scenes/cornell_box.json $sm --spp 16384 --out /tmp/ref256 --quiet ) >> $R/timings.txt 2>&1
cp -r /tmp/ref256 $R/ref256 2>/dev/null
tar czf $OUT/h100.tgz -C /tmp res
ls -la $OUT
