#!/usr/bin/env bash
# kill a run at random moments; after each kill the view must load the run dir, then --resume goes on
set -u
D=/tmp/s15/kv; rm -rf $D; B=/work/main/.venv/bin
$B/bt-robot run --no-render --seed 7 --sessions 4 --run-dir $D > /dev/null 2>&1 & pid=$!
for i in 1 2 3 4 5 6; do
  s=$(python3 -c "import random; print(round(random.Random($i).uniform(0.5, 4.0), 2))")
  sleep $s; kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
  $B/python -c "
from bt_robot.viz.run_dir import load_recording
r = load_recording('$D'); print('kill $i after ${s} s: view loads', len(r.tree_snapshots), 'snapshots,', len(r.robot_path), 'states')" 2>&1 | tail -1
  $B/bt-robot run --resume $D > /dev/null 2>&1 & pid=$!
done
wait $pid; echo "resumed run rc $?"
$B/bt-robot check $D | tail -1
$B/python -c "
from bt_robot.viz.run_dir import load_recording
r = load_recording('$D'); print('finished: view loads', len(r.tree_snapshots), 'snapshots,', len(r.live.learning), 'sessions')"
