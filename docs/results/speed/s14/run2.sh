#!/bin/sh
# run2.sh CHECKOUT [cold]: the seeded 2-session run (run --no-render --seed 0 --sessions 2) in a fresh run dir;
# "cold": BT_ROBOT_CACHE a new empty folder (no prior training, prior KB, paths kept from earlier runs)
mkdir -p /tmp/s14bench; D=$(mktemp -d /tmp/s14bench/r2.XXXXXX)
[ "$2" = cold ] && export BT_ROBOT_CACHE="$D/cache"
cd /tmp && PYTHONPATH="$1" /work/main/.venv/bin/python -m bt_robot.cli run --no-render --seed 0 --sessions 2 --run-dir "$D/r"; rc=$?
rm -rf "$D"; exit $rc
