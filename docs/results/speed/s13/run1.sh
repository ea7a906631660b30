#!/bin/sh
# run1.sh CHECKOUT: one `run --no-render --max-ticks 1` in a fresh run dir, the code CHECKOUT's (cwd /tmp, not a checkout)
cd /tmp; D=$(mktemp -d /tmp/speed13/r1.XXXXXX)
PYTHONPATH="$1" /work/main/.venv/bin/python -m bt_robot.cli run --no-render --max-ticks 1 --run-dir "$D/r"; rc=$?
rm -rf "$D"; exit $rc
