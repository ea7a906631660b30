#!/usr/bin/env bash
# Sizes of a run's files, main (7c4a85e, a detached worktree at $BASE) against this branch ($BRANCH):
# the seeded 2-session run and a 6-session --relation-rule random --seed 100 run, no rendering.
#   bash sizes.sh > sizes.txt
set -eu
BASE=${BASE:-/tmp/record15/base}; BRANCH=${BRANCH:-/work/wt/record15}; OUT=${OUT:-/tmp/record15/sizes}
PY=/work/main/.venv/bin/python
rm -rf "$OUT"; mkdir -p "$OUT"
uptime
for name in s0 r100; do
  if [ $name = s0 ]; then args="--seed 0 --sessions 2"; else args="--relation-rule random --seed 100 --sessions 6"; fi
  for who in main branch; do
    if [ $who = main ]; then src=$BASE; else src=$BRANCH; fi
    d=$OUT/${who}_$name
    (cd "$src" && PYTHONPATH=$src $PY -m bt_robot.cli run --no-render $args --run-dir "$d" > "$d.log" 2>&1)
    echo "== $who, run --no-render $args: $(tail -1 "$d.log" | cut -d';' -f1)"
    for f in tree.jsonl robot.jsonl; do
      echo "  $f: $(stat -c %s "$d/$f") bytes, $(wc -l < "$d/$f") lines"
    done
    echo "  the run's record files (every file at the top of the run dir): $(find "$d" -maxdepth 1 -type f -printf '%s\n' | awk '{s+=$1} END {print s}') bytes"
    echo "  kb/: $(du -sb "$d/kb" | cut -f1) bytes; model/: $(du -sb "$d/model" | cut -f1) bytes; the whole dir: $(du -sb "$d" | cut -f1) bytes"
  done
done
