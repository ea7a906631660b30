"""The cumulative import time (python -X importtime's stderr, FILE) of chosen modules, with the chain of modules
that imported each."""
import sys

NAMES = sys.argv[2:] or ["torch", "numpy", "matplotlib", "matplotlib.pyplot", "matplotlib.figure", "bt_robot.robot",
                         "rdflib", "py_trees", "pyoxigraph", "yaml", "pyparsing", "mpl_toolkits.mplot3d",
                         "rdflib.plugins.parsers.notation3", "importlib.metadata", "urllib.request"]
rows = []
for line in open(sys.argv[1]):
    if not line.startswith("import time:") or "|" not in line or "cumulative" in line:
        continue
    a, b, name = line.rstrip("\n").split("|", 2)
    rows.append(((len(name) - len(name.lstrip())) // 2, name.strip(), int(b)))
for i, (depth, name, cum) in enumerate(rows):
    if name in NAMES:
        chain, d = [], depth
        for j in range(i + 1, len(rows)):
            if rows[j][0] < d:
                chain.append(rows[j][1])
                d = rows[j][0]
            if d == 0:
                break
        print(f"{cum / 1000:7.1f} ms {name:34s} <- {' < '.join(chain[:6])}")
