#!/bin/bash
# farm-bench of a whole rendered `bt-robot run --seed 0 --sessions 2` (a new run dir each time):
# A this branch, B main at 7c4a85e, in turn
HERE=$(cd "$(dirname "$0")" && pwd)
BRANCH=$(cd "$HERE/../../../../.." && pwd)
BASE=${BASE:-/tmp/render15/base}  # a detached worktree of main at 7c4a85e
PY=/work/main/.venv/bin/python
one() { echo "d=\$(mktemp -d /tmp/render15/fb.XXXX); cd $1 && PYTHONPATH=$1 $PY -m bt_robot.cli run --seed 0 --sessions 2 --run-dir \$d/run; s=\$?; rm -rf \$d; exit \$s"; }
echo "# load: $(cut -d' ' -f1-3 /proc/loadavg)"
farm-bench -n 7 --warmup 1 --timeout 800 --vs "sh -c '$(one $BASE)'" -- sh -c "$(one $BRANCH)"
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
