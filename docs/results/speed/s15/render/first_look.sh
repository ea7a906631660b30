#!/bin/bash
# first_look.py in fresh processes, main (head camera on SAPIEN's default pack) and this branch in turn, 3 rounds
HERE=$(cd "$(dirname "$0")" && pwd)
BRANCH=$(cd "$HERE/../../../../.." && pwd)
BASE=${BASE:-/tmp/render15/base}  # a detached worktree of main at 7c4a85e
PY=/work/main/.venv/bin/python
for r in 1 2 3; do
  for side in main branch; do
    if [ $side = main ]; then dir=$BASE; else dir=$BRANCH; fi
    echo "# round $r, $side ($(git -C $dir rev-parse --short HEAD)); load: $(cut -d' ' -f1-3 /proc/loadavg)"
    (cd $dir && PYTHONPATH=$dir LOOKS=6 $PY $HERE/first_look.py)
  done
done
