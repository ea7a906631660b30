#!/bin/sh
# run2s.sh CHECKOUT: the seeded 2-session run in a fresh run dir, the code CHECKOUT's (cwd /tmp)
cd /tmp; D=$(mktemp -d /tmp/speed13/r2.XXXXXX)
PYTHONPATH="$1" /work/main/.venv/bin/python -m bt_robot.cli run --no-render --seed 0 --sessions 2 --run-dir "$D/r"; rc=$?
rm -rf "$D"; exit $rc
