#!/bin/sh
# run1.sh CHECKOUT: a 1-tick run (run --no-render --max-ticks 1) in a fresh run dir, removed after
mkdir -p /tmp/s14bench; D=$(mktemp -d /tmp/s14bench/r1.XXXXXX)
cd /tmp && PYTHONPATH="$1" /work/main/.venv/bin/python -m bt_robot.cli run --no-render --max-ticks 1 --run-dir "$D/r"; rc=$?
rm -rf "$D"; [ $rc = 3 ] && exit 0; exit $rc
