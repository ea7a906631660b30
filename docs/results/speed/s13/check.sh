#!/bin/bash
# check.sh LABEL: the seeded 2-session run of this worktree's code (cwd and PYTHONPATH the worktree),
# against /work/baseline/run (main at cfe6034): compare.sh (facts, qa, beliefs), cmp_rest.py (tree,
# robot and sessions less timing fields), report.md after its title line, the two plots' bytes
W=$(cd "$(dirname "$0")/../../../.." && pwd); cd "$W"; export PYTHONPATH="$W"
D=/tmp/speed13/runs/check-$$; rm -rf "$D"
echo "# $(date -u '+%Y-%m-%d %H:%M') $1 at $(git rev-parse --short HEAD)$(git diff --quiet || echo '+changes'): run --no-render --seed 0 --sessions 2, then compare.sh, cmp_rest.py, report and plots"
/work/main/.venv/bin/python -m bt_robot.cli run --no-render --seed 0 --sessions 2 --run-dir "$D" > "$D.log" 2>&1; echo "exit $?"
bash /work/baseline/compare.sh "$D"
/work/main/.venv/bin/python "$W/docs/results/speed/s13/cmp_rest.py" /work/baseline/run "$D"
# the table's last column, train s, is a duration: blanked on both sides
strip() { tail -n +2 "$1" | sed -E 's/\| [0-9.]+ \|$/| (train s) |/'; }
if diff -q <(strip /work/baseline/run/report.md) <(strip "$D/report.md") >/dev/null; then echo "same report.md (after its title line; train s, a duration, aside)"; else echo "DIFF report.md"; diff <(strip /work/baseline/run/report.md) <(strip "$D/report.md"); fi
for p in sessions curves; do cmp -s /work/baseline/run/plots/$p.png "$D/plots/$p.png" && echo "same plots/$p.png" || echo "DIFF plots/$p.png"; done
rm -rf "$D" "$D.log"
