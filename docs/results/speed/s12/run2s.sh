#!/bin/sh
# the seeded 2-session run in a fresh run dir; the code is PYTHONPATH's
cd /tmp/start8; unset PYTHONDONTWRITEBYTECODE
D=$(mktemp -d /tmp/start8/s.XXXXXX); rmdir $D
/work/main/.venv/bin/python -m bt_robot.cli run --no-render --seed 0 --sessions 2 --run-dir $D
rc=$?; rm -rf $D; exit $rc
