#!/bin/bash
# farm-bench of `pytest tests/world/ tests/test_long_run.py` (the rendered tests among them): A this
# branch (with its new test_head_shaders.py, which renders with SAPIEN's default pack), B main at 7c4a85e
HERE=$(cd "$(dirname "$0")" && pwd)
BRANCH=$(cd "$HERE/../../../../.." && pwd)
BASE=${BASE:-/tmp/render15/base}  # a detached worktree of main at 7c4a85e
PY=/work/main/.venv/bin/python
one() { echo "cd $1 && PYTHONPATH=$1 exec $PY -m pytest -q -p no:cacheprovider tests/world/ tests/test_long_run.py"; }
echo "# load: $(cut -d' ' -f1-3 /proc/loadavg)"
farm-bench -n 3 --warmup 1 --timeout 900 --vs "sh -c '$(one $BASE)'" -- sh -c "$(one $BRANCH)"
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
