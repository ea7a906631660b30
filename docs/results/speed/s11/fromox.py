"""from_ox on four typical terms, 20,000 times each: as made afresh (bt_robot.kb.store._from_ox where it exists, else from_ox) and read back from a dict"""
import time
import pyoxigraph as ox
import bt_robot.kb.store as st
fresh = getattr(st, "_from_ox", st.from_ox)
X = "http://www.w3.org/2001/XMLSchema#"
terms = [ox.NamedNode("https://w3id.org/bt-robot/entity/mug.o"), ox.Literal("3", datatype=ox.NamedNode(X + "integer")),
         ox.Literal("human-confirmed"), ox.Literal("2026-01-05T08:00:00+00:00", datatype=ox.NamedNode(X + "dateTime"))]
cache = {}
def read_back(t):
    r = cache.get(t)
    if r is None:
        r = cache[t] = fresh(t)
    return r
for f, name in ((fresh, "made afresh"), (read_back, "read back")):
    t0 = time.perf_counter()
    for _ in range(20000):
        for t in terms:
            f(t)
    print(f"{name}: {(time.perf_counter() - t0) / 80000 * 1e6:.2f} us a term")
