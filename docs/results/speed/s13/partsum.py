"""Sums parts.py outputs with '== WHO round N' headers: per part, main's and speed13's median (min-max) ms and calls."""
import re, statistics, collections, sys
for fn in sys.argv[1:]:
    d = collections.defaultdict(lambda: collections.defaultdict(list)); who = None
    loop = collections.defaultdict(list)
    for line in open(fn):
        m = re.match(r"== (\S+) round", line)
        if m: who = m.group(1); continue
        m = re.search(r"(\d+) q per CPU min", line)
        if m and who: loop[who].append(int(m.group(1)))
        m = re.match(r"\s+(\S+)\s+([\d.]+) ms\s+(\d+) calls", line)
        if m and who: d[m.group(1)][who].append((float(m.group(2)), int(m.group(3))))
    print(fn)
    for w, v in loop.items():
        print(f"  questions per CPU minute (every thread), {w}: median {statistics.median(v):.0f} ({min(v)}-{max(v)}), n {len(v)}")
    for k in d:
        row = []
        for w in ("main", "speed13"):
            v = d[k][w]
            if v:
                row.append(f"{w} {statistics.median([x for x, _ in v]):7.1f} ms ({min(x for x, _ in v):.0f}-{max(x for x, _ in v):.0f}), {v[0][1]} calls")
        print(f"  {k:36s} " + " | ".join(row))
