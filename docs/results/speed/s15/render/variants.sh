#!/bin/bash
# Why the head pack writes Position as it does: compare_packs.py (main's head camera, SAPIEN's default
# pack) against variants of the head pack's Position line, and against SAPIEN's own `trivial` pack.
HERE=$(cd "$(dirname "$0")" && pwd)
BRANCH=$(cd "$HERE/../../../../.." && pwd)
BASE=${BASE:-/tmp/render15/base}  # a detached worktree of main at 7c4a85e
PY=/work/main/.venv/bin/python
HEAD=$BRANCH/bt_robot/world/shaders/head
T=$(mktemp -d /tmp/render15/variants.XXXX)
LINE='  outPosition = vec4(inPositionRaw.xyz, 1.0);'
grep -qF "$LINE" $HEAD/gbuffer.frag || { echo "the head pack's Position line is not '$LINE'"; exit 1; }
mk() {  # mk NAME NEW_LINE
  mkdir -p $T/$1 && cp $HEAD/*.vert $HEAD/composite0.frag $T/$1/ && sed "s|^$LINE\$|$2|" $HEAD/gbuffer.frag > $T/$1/gbuffer.frag
}
mk w_camera '  outPosition = inPositionRaw;'
mk w_depth '  outPosition = vec4(inPositionRaw.xyz, gl_FragCoord.z);'
cd $BASE && export PYTHONPATH=$PWD
echo "# load: $(cut -d' ' -f1-3 /proc/loadavg)"
for pack in $HEAD $T/w_camera $T/w_depth /work/main/.venv/lib/python3.11/site-packages/sapien/vulkan_shader/trivial; do
  echo "## $(basename $pack): $(grep -h 'outPosition = ' $pack/gbuffer.frag | sed 's/^ *//')"
  N=8 $PY $HERE/compare_packs.py $pack | grep -v "^   " | sed 's/ w0 .*//' 
done
rm -rf $T
