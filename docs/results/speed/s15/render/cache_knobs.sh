#!/bin/bash
HERE=$(cd "$(dirname "$0")" && pwd)
# The first take_picture (SAPIEN default pack) of fresh processes under Mesa's shader-cache knobs.
BASE=${BASE:-/tmp/render15/base}  # a detached worktree of main at 7c4a85e
cd $BASE && export PYTHONPATH=$PWD  # main at 7c4a85e: its head camera on SAPIEN's default pack
PY=/work/main/.venv/bin/python
run() { echo "$1: $(env $2 LOOKS=2 $PY $HERE/first_look.py | $PY -c 'import json,sys; d=json.load(sys.stdin); print("first take_picture", d["looks"][0]["take_picture"], "s; second look", round(d["looks"][1]["take_picture"]+d["looks"][1]["seg"],4), "s")')"; }
echo "# uptime: $(uptime)"
for i in 1 2; do run "as is (~/.cache/mesa_shader_cache_db) #$i" ""; done
for i in 1 2; do run "MESA_SHADER_CACHE_DISABLE=true #$i" "MESA_SHADER_CACHE_DISABLE=true"; done
rm -rf /tmp/render15/mesacache
for i in 1 2 3; do run "MESA_SHADER_CACHE_DIR=/tmp/render15/mesacache (new, then reused) #$i" "MESA_SHADER_CACHE_DIR=/tmp/render15/mesacache"; echo "   its size: $(du -sk /tmp/render15/mesacache | cut -f1) kB"; done
rm -rf /tmp/render15/mesacache2
for i in 1 2; do run "MESA_DISK_CACHE_SINGLE_FILE=1 MESA_SHADER_CACHE_DIR=/tmp/render15/mesacache2 #$i" "MESA_DISK_CACHE_SINGLE_FILE=1 MESA_SHADER_CACHE_DIR=/tmp/render15/mesacache2"; echo "   its size: $(du -sk /tmp/render15/mesacache2 | cut -f1) kB"; done
for i in 1 2; do run "head pack (bt_robot/world/shaders/head) #$i" "SHADER=$HERE/../../../../../bt_robot/world/shaders/head"; done
for i in 1 2; do run "SAPIEN trivial pack #$i" "SHADER=/work/main/.venv/lib/python3.11/site-packages/sapien/vulkan_shader/trivial"; done
echo "# uptime after: $(uptime)"
