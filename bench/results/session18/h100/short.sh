#!/usr/bin/env bash
# The first three steps of run.sh alone (about 4 minutes), for a session with little device time
# left: the render techniques' frames per second, the lights' first shots, rows in flight on/off.
set -u
source bench/results/session18/h100/device_env.sh
S=$OUT/summary.txt
timeout 100 bench/render_techniques.sh --bin $B --device gpu --frames 300 $R/render_techniques.md > $R/render.log 2>&1
echo "render exit $? at $SECONDS s" >> $S; cp $R/render_techniques.md $R/machine.txt $OUT/ 2>/dev/null
timeout 40 bench/lights_first_shot.sh --bin $B --device gpu --reps 3 > $R/lights.md 2>&1
echo "lights exit $? at $SECONDS s" >> $S; cp $R/lights.md $OUT/
timeout 80 bash bench/results/session18/h100/async.sh > /dev/null 2>&1; echo "async done at $SECONDS s" >> $S
tar czf $OUT/res.tgz -C /tmp res
cat $S $R/machine.txt $R/render_techniques.md $R/lights.md $OUT/async.txt
