"""Summarise bench_robot outputs with '== WHO round N' headers: per who, the no-render and rendered
questions/min (wall), the loop's thread CPU questions per CPU minute, and less the first look."""
import re, sys, statistics
from collections import defaultdict
rows = defaultdict(lambda: defaultdict(list))
who = None; mode = None
for line in open(sys.argv[1]):
    m = re.match(r"== (\S+) round", line)
    if m: who = m.group(1); continue
    if line.startswith("[SAPIEN"): mode = "render"
    elif line.startswith("[ray-cast"): mode = "norender"
    m = re.search(r"questions in ([\d.]+) s wall \(([\d.]+) questions/min", line)
    if m: rows[who][mode + " q/min wall"].append(float(m.group(2)))
    m = re.search(r"thread CPU ([\d.]+) s: (\d+) questions per CPU minute", line)
    if m: rows[who][mode + " q/CPU-min of the loop thread"].append(float(m.group(2)))
    m = re.search(r"less its first look: (\d+) questions per minute", line)
    if m and mode == "render": rows[who][mode + " q/min less the first look"].append(float(m.group(1)))
for w, d in rows.items():
    for k, v in d.items():
        print(f"{w:8s} {k:40s} min {min(v):7.0f} median {statistics.median(v):7.0f} max {max(v):7.0f}  (n {len(v)})")
