#!/bin/bash
# A look's cost with the pack's composite pass (this branch) and without it (the pack at 997bc84:
# the raster pass alone, Color straight from it): two cameras in one world, at every location of the
# default scene, 3 rounds, the two cameras' order alternating (look_cost.py)
HERE=$(cd "$(dirname "$0")" && pwd)
BRANCH=$(cd "$HERE/../../../../.." && pwd)
PY=/work/main/.venv/bin/python
T=$(mktemp -d /tmp/render15/lookcost.XXXX)
mkdir -p $T/raster_only
for f in gbuffer.vert gbuffer.frag; do git -C $BRANCH show 997bc84:bt_robot/world/shaders/head/$f > $T/raster_only/$f; done
echo "# load: $(cut -d' ' -f1-3 /proc/loadavg)"
for i in 1 2; do (cd $BRANCH && PYTHONPATH=$BRANCH $PY $HERE/look_cost.py $T/raster_only $BRANCH/bt_robot/world/shaders/head); done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
rm -rf $T
