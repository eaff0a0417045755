#!/usr/bin/env bash
# Cornell box fixed costs on the device: cold pipeline cache, no cache, resume 1e-3 -> 1e-4
# against a straight 1e-4 bake, and the lightmap; one line per bake into $S.
# Called by run.sh with B (the radiosity binary) and S (the summary file) set.
set -u
c=scenes/cornell_box.json
rm -rf /tmp/xdg; $B bake $c --device gpu --out /tmp/cold --quiet --snapshot-every 0 > /dev/null 2>&1
RADIOSITY_PIPELINE_CACHE=0 $B bake $c --device gpu --out /tmp/nocache --quiet --snapshot-every 0 > /dev/null 2>&1
$B bake $c --device gpu --out /tmp/r --quiet --snapshot-every 0 > /dev/null 2>&1
$B bake $c --device gpu --out /tmp/r --quiet --snapshot-every 0 --resume /tmp/r --tolerance 1e-4 > /dev/null 2>&1
$B bake $c --device gpu --out /tmp/st --quiet --snapshot-every 0 --tolerance 1e-4 > /dev/null 2>&1
cmp /tmp/r/surfaces.csv /tmp/st/surfaces.csv >> $S 2>&1 && echo "resume 1e-3 -> 1e-4 surfaces.csv identical to straight 1e-4" >> $S
$B bake $c --device gpu --out /tmp/l --quiet --snapshot-every 0 --lightmap > /dev/null 2>&1
for d in cold nocache r st l; do python3 -c "
import json; r=json.load(open('/tmp/$d/run.json')); t=r['timings']
print('$d', 'cache', r['device'].get('pipeline_cache'), ' '.join('%s %.4f' % (k, v) for k, v in t.items() if k.endswith('_s')), 'shots', r['result']['shots'])" >> $S 2>&1; done
