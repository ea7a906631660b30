"""kb_ropen.py STORE_DIR: opens a run's Oxigraph store read-only three times and prints each open's seconds (what replaying its write-ahead log costs)."""
import sys, time, pyoxigraph as ox
p = sys.argv[1]
ts = []
for i in range(3):
    t = time.perf_counter(); s = ox.Store.read_only(p); n = len(s); ts.append(time.perf_counter() - t); del s
print(p, "quads", n, "read-only open s", [round(x, 3) for x in ts])
