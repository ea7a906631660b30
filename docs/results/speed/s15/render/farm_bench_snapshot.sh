#!/bin/bash
# farm-bench of `bt-robot scene snapshot default` (rendered: the head camera's look and the view from
# behind the robot): A this branch, B main at 7c4a85e, in turn
HERE=$(cd "$(dirname "$0")" && pwd)
BRANCH=$(cd "$HERE/../../../../.." && pwd)
BASE=${BASE:-/tmp/render15/base}  # a detached worktree of main at 7c4a85e
PY=/work/main/.venv/bin/python
one() { echo "d=\$(mktemp -d /tmp/render15/fs.XXXX); cd $1 && PYTHONPATH=$1 $PY -m bt_robot.cli scene snapshot default -o \$d/s.png; s=\$?; rm -rf \$d; exit \$s"; }
echo "# load: $(cut -d' ' -f1-3 /proc/loadavg)"
farm-bench -n 5 --warmup 1 --timeout 600 --vs "sh -c '$(one $BASE)'" -- sh -c "$(one $BRANCH)"
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
