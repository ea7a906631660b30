#!/usr/bin/env bash
# bench/bench_robot.py's no-render run (bench_norender.py: its run_once, render False), --sessions 2,
# main (7c4a85e at $BASE) and this branch interleaved, $ROUNDS rounds, uptime before each.
#   bash bench.sh > bench.txt
set -eu
BASE=${BASE:-/tmp/record15/base}; BRANCH=${BRANCH:-/work/wt/record15}; ROUNDS=${ROUNDS:-5}
PY=/work/main/.venv/bin/python; HERE=$(cd "$(dirname "$0")" && pwd)
for r in $(seq "$ROUNDS"); do
  for who in main branch; do
    if [ $who = main ]; then src=$BASE; else src=$BRANCH; fi
    echo "round $r, $who; $(uptime)"
    (cd "$src" && PYTHONPATH=$src $PY "$HERE/bench_norender.py" --sessions 2 2>&1 | tail -1)
  done
done
