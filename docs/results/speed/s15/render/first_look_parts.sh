#!/bin/bash
# What a process's first look is made of (SAPIEN's default pack on main at 7c4a85e): a perf profile of
# it, a probe pack that only adds the BRDF table's sampler to the head pack, the GIL during it, and
# the head pack's pictures against the default pack's at N random poses.
HERE=$(cd "$(dirname "$0")" && pwd)
BRANCH=$(cd "$HERE/../../../../.." && pwd)
BASE=${BASE:-/tmp/render15/base}  # a detached worktree of main at 7c4a85e
PY=/work/main/.venv/bin/python
T=$(mktemp -d /tmp/render15/parts.XXXX)
cd $BASE && export PYTHONPATH=$PWD
echo "# uptime: $(uptime)"
echo "## perf record -F 499 -g of first_look.py (default pack), samples by thread and by library"
perf record -q -F 499 -g -o $T/perf.data $PY $HERE/first_look.py > $T/first.json 2>/dev/null
$PY -c 'import json,sys; d=json.load(open(sys.argv[1])); print("first take_picture", d["looks"][0]["take_picture"], "s (under perf)")' $T/first.json
perf report -i $T/perf.data --sort comm,dso --stdio --no-children -g none 2>/dev/null | grep "%" | head -8
perf script -i $T/perf.data 2>/dev/null | awk '/^[^ \t]/{h=$1" tid "$2; first=1; next} first==1{if($0 ~ /perf-[0-9]+\.map/) print h; first=0}' | sort | uniq -c | sort -rn | head -4 | sed 's/^/   samples whose top frame is JIT-compiled code: /'
echo "## probe: the head pack plus 'uniform sampler2D samplerBRDFLUT' (set 3, binding 1) read once"
mkdir -p $T/probe && cp $BRANCH/bt_robot/world/shaders/head/*.vert $BRANCH/bt_robot/world/shaders/head/composite0.frag $T/probe/
$PY - "$BRANCH/bt_robot/world/shaders/head/gbuffer.frag" "$T/probe/gbuffer.frag" <<'PYEOF'
import sys
s = open(sys.argv[1]).read()
s = s.replace("} sceneBuffer;\n", "} sceneBuffer;\nlayout(set = 3, binding = 1) uniform sampler2D samplerBRDFLUT;\n", 1)
assert "  outLighting = vec4(" in s
s = s.replace("  outLighting = vec4(", "  light += 0.001 * texture(samplerBRDFLUT, vec2(0.5, 0.5)).xxx;\n  outLighting = vec4(")
open(sys.argv[2], "w").write(s)
PYEOF
for pack in "$BRANCH/bt_robot/world/shaders/head" "$T/probe"; do
  SHADER=$pack LOOKS=2 $PY $HERE/first_look.py | $PY -c 'import json,sys; d=json.load(sys.stdin); print(sys.argv[1], ": first take_picture", d["looks"][0]["take_picture"], "s")' "$(basename $pack)"
done
echo "## the GIL during the first take_picture (default pack)"
$PY $HERE/gil_check.py
echo "## the head pack against the default pack, N=40 random poses"
N=40 $PY $HERE/compare_packs.py $BRANCH/bt_robot/world/shaders/head | tail -2
echo "# uptime after: $(uptime)"
rm -rf $T
