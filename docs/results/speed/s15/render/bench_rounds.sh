#!/bin/bash
# bench/bench_robot.py --sessions 2: main (7c4a85e, detached worktree) and render15 in turn, N rounds
N=${N:-4}
HERE=$(cd "$(dirname "$0")" && pwd)
BRANCH=$(cd "$HERE/../../../../.." && pwd)
BASE=${BASE:-/tmp/render15/base}  # a detached worktree of main at 7c4a85e
PY=/work/main/.venv/bin/python
for r in $(seq 1 $N); do
  for side in main render15; do
    if [ $side = main ]; then dir=$BASE; else dir=$BRANCH; fi
    echo "# round $r, $side ($(git -C $dir rev-parse --short HEAD)); load: $(cut -d' ' -f1-3 /proc/loadavg)"
    (cd $dir && PYTHONPATH=$dir $PY bench/bench_robot.py --sessions 2)
  done
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
