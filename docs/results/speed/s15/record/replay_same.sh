#!/usr/bin/env bash
# The replay is the same: main (7c4a85e at $BASE) and this branch each make the seeded 2-session run
# with training ended within its tick (scripts/compare_run_files.py --make, so that the two runs tick
# alike), each reads its own run back with its own code (replay_dump.py: the tree snapshots and
# robot states less timing, ids by first appearance), and the two dumps are compared byte for byte;
# then scripts/compare_run_files.py (this branch's) compares the two directories; then main's
# 6-session run (sizes.sh made it) is read by main's reader and by this branch's and compared.
#   bash replay_same.sh > replay_same.txt
set -u
BASE=${BASE:-/tmp/record15/base}; BRANCH=${BRANCH:-/work/wt/record15}; OUT=${OUT:-/tmp/record15/same}
PY=/work/main/.venv/bin/python; HERE=$(cd "$(dirname "$0")" && pwd)
rm -rf "$OUT"; mkdir -p "$OUT"
for who in main branch; do
  if [ $who = main ]; then src=$BASE; else src=$BRANCH; fi
  (cd "$src" && PYTHONPATH=$src $PY scripts/compare_run_files.py --make "$OUT/$who" > "$OUT/$who.log" 2>&1)
  (cd "$src" && PYTHONPATH=$src $PY "$HERE/replay_dump.py" "$OUT/$who" "$OUT/$who.json")
  echo "  $who tree.jsonl: $(stat -c %s "$OUT/$who/tree.jsonl") bytes"
done
cmp "$OUT/main.json" "$OUT/branch.json" && echo "the two replays: the same bytes"
(cd "$BRANCH" && PYTHONPATH=$BRANCH $PY scripts/compare_run_files.py "$OUT/main" "$OUT/branch")
for who in main branch; do
  if [ $who = main ]; then src=$BASE; else src=$BRANCH; fi
  (cd "$src" && PYTHONPATH=$src $PY "$HERE/replay_dump.py" /tmp/record15/sizes/main_r100 "$OUT/r100_read_by_$who.json")
done
cmp "$OUT/r100_read_by_main.json" "$OUT/r100_read_by_branch.json" && echo "main's 6-session run read by main and by this branch: the same"
