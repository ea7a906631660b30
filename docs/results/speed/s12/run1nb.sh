#!/bin/sh
# run1.sh with bytecode writing off, on a copy of the code that has no __pycache__
cd /tmp/start8; export PYTHONDONTWRITEBYTECODE=1
D=$(mktemp -d /tmp/start8/r.XXXXXX); rmdir $D
exec /work/main/.venv/bin/python -m bt_robot.cli run --no-render --max-ticks 1 --sessions 1 --run-dir $D
