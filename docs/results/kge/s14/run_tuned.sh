#!/usr/bin/env bash
# One bench_kge_tuned.py run from a checkout, its output saved with the command, the tree, the
# start and end time and load: run_tuned.sh CHECKOUT OUT_STEM [bench flags...]
# (PyKEEN's torch_max_mem "Encountered tensors on device_types={'cpu'}" log lines, one per
# evaluation call on either checkout, are left out of the text file.)
set -euo pipefail
tree=$1; out=$2; shift 2
py=/work/main/.venv/bin/python
{
  echo "\$ $py bench/bench_kge_tuned.py $* --out $out.json"
  echo "tree: $tree ($(git -C "$tree" log -1 --format='%h %s' | cut -c1-60))"
  echo "start $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
  cd "$tree" && PYTHONPATH="$tree" $py bench/bench_kge_tuned.py "$@" --out "$out.json" 2>&1 | grep -v "Encountered tensors on device_types"
  echo "end $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
} > "$out.txt"
