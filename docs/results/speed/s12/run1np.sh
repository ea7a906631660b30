#!/bin/sh
cd /tmp/start8; unset PYTHONDONTWRITEBYTECODE
D=$(mktemp -d /tmp/start8/r.XXXXXX); rmdir $D
exec /work/main/.venv/bin/python noplot.py (this folder) run --no-render --max-ticks 1 --sessions 1 --run-dir $D
