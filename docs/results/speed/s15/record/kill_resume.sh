#!/usr/bin/env bash
# A run killed (SIGKILL) mid-way, read back, resumed, read back; main (7c4a85e at $BASE) and this
# branch. What the view's reader (load_recording) says of the killed run's tree.jsonl and robot.jsonl.
#   bash kill_resume.sh > kill_resume.txt
set -u
BASE=${BASE:-/tmp/record15/base}; BRANCH=${BRANCH:-/work/wt/record15}; OUT=${OUT:-/tmp/record15/kill}; AFTER=${AFTER:-5}
PY=/work/main/.venv/bin/python
rm -rf "$OUT"; mkdir -p "$OUT"
HERE=$(cd "$(dirname "$0")" && pwd)
for who in main branch; do
  if [ $who = main ]; then src=$BASE; else src=$BRANCH; fi
  d=$OUT/$who
  cd "$src"
  PYTHONPATH=$src $PY -m bt_robot.cli run --no-render --relation-rule random --seed 100 --sessions 6 --run-dir "$d" > "$d.log" 2>&1 &
  pid=$!; sleep "$AFTER"; kill -KILL $pid; wait $pid 2>/dev/null
  echo "== $who: killed after ${AFTER} s ($(grep -c 'trained:' "$d.log") sessions trained)"
  PYTHONPATH=$src $PY "$HERE/read_back.py" "$d"
  PYTHONPATH=$src $PY -m bt_robot.cli run --no-render --resume "$d" > "$d.resume.log" 2>&1
  echo "== $who: resumed: $(tail -1 "$d.resume.log" | cut -d';' -f1)"
  PYTHONPATH=$src $PY "$HERE/read_back.py" "$d"
done
