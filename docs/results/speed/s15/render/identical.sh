#!/bin/bash
# The seeded runs: rendered, main against this branch (cmp); no rendering, this branch against /work/baseline/run
HERE=$(cd "$(dirname "$0")" && pwd)
BRANCH=$(cd "$HERE/../../../../.." && pwd)
BASE=${BASE:-/tmp/render15/base}  # a detached worktree of main at 7c4a85e
PY=/work/main/.venv/bin/python
T=$(mktemp -d /tmp/render15/ident.XXXX)
(cd $BASE && PYTHONPATH=$BASE $PY -m bt_robot.cli run --seed 0 --sessions 2 --run-dir $T/main > $T/main.log 2>&1)
(cd $BRANCH && PYTHONPATH=$BRANCH $PY -m bt_robot.cli run --seed 0 --sessions 2 --run-dir $T/branch > $T/branch.log 2>&1)
echo "# rendered, main $(git -C $BASE rev-parse --short HEAD) against the branch $(git -C $BRANCH rev-parse --short HEAD)"
grep "^done" $T/main.log $T/branch.log | sed "s|$T/||"
for f in facts.jsonl qa.jsonl beliefs.jsonl; do cmp $T/main/$f $T/branch/$f && echo "same $f"; done
(cd $BRANCH && PYTHONPATH=$BRANCH $PY -m bt_robot.cli run --no-render --seed 0 --sessions 2 --run-dir $T/nr > /dev/null 2>&1)
echo "# no rendering, the branch against /work/baseline/run"
bash /work/baseline/compare.sh $T/nr
rm -rf $T
