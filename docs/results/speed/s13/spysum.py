"""Sums a py-spy raw file (``py-spy record -f raw``): inclusive and own shares by function, of all
samples or of those under a frame whose text holds ``--under TEXT``.

    python spysum.py FILE [--under TEXT] [--top 80]
"""
import argparse
import collections

ap = argparse.ArgumentParser()
ap.add_argument("file")
ap.add_argument("--under", default="")
ap.add_argument("--top", type=int, default=80)
a = ap.parse_args()
incl = collections.Counter()
own = collections.Counter()
total = 0


def key(f: str) -> str:
    if " (" not in f:
        return f
    name, rest = f.split(" (", 1)
    return f"{name} {rest.split(':')[0].rstrip(')')}"


for line in open(a.file):
    stack, n = line.rstrip("\n").rsplit(" ", 1)
    frames = stack.split(";")
    if a.under and not any(a.under in f for f in frames):
        continue
    total += int(n)
    for k in {key(f) for f in frames}:
        incl[k] += int(n)
    own[key(frames[-1])] += int(n)
print(f"samples {total}" + (f" under {a.under!r}" if a.under else ""))
for k, v in incl.most_common(a.top):
    print(f"{v / total * 100:5.1f}% {k}")
print("--- own (top 25)")
for k, v in own.most_common(25):
    print(f"{v / total * 100:5.1f}% {k}")
