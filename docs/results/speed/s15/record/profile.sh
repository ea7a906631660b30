#!/usr/bin/env bash
# cProfile of the seeded 2-session no-render run, main (7c4a85e at $BASE) and this branch
# interleaved, $ROUNDS rounds: Recorder.__call__'s cumulative time against RobotRun.run's.
#   bash profile.sh > profile.txt
#   RUN=r100 bash profile.sh > profile_r100.txt     the 6-session --relation-rule random --seed 100 run
set -eu
BASE=${BASE:-/tmp/record15/base}; BRANCH=${BRANCH:-/work/wt/record15}; OUT=${OUT:-/tmp/record15/prof}; ROUNDS=${ROUNDS:-3}
PY=/work/main/.venv/bin/python; HERE=$(cd "$(dirname "$0")" && pwd)
ARGS="--seed 0 --sessions 2"; [ "${RUN:-s0}" = r100 ] && ARGS="--relation-rule random --seed 100 --sessions 6"
rm -rf "$OUT"; mkdir -p "$OUT"
for r in $(seq "$ROUNDS"); do
  for who in main branch; do
    if [ $who = main ]; then src=$BASE; else src=$BRANCH; fi
    echo "round $r, $who; $(uptime)"
    (cd "$src" && PYTHONPATH=$src $PY -m cProfile -o "$OUT/${who}_$r.prof" -m bt_robot.cli run --no-render $ARGS \
       --run-dir "$OUT/${who}_$r" > "$OUT/${who}_$r.log" 2>&1)
    $PY "$HERE/profile_recorder.py" "$OUT/${who}_$r.prof"
  done
done
