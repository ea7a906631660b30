#!/bin/sh
# one `run --no-render --max-ticks 1 --sessions 1` in a fresh run dir; the code is PYTHONPATH's (cwd is not a checkout)
cd /tmp/start8; unset PYTHONDONTWRITEBYTECODE
D=$(mktemp -d /tmp/start8/r.XXXXXX); rmdir $D
exec /work/main/.venv/bin/python -m bt_robot.cli run --no-render --max-ticks 1 --sessions 1 --run-dir $D
