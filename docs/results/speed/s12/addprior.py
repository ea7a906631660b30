"""The prior graph into a new KB, its parts timed: the 786 facts to quads (rdflib terms), the quads to pyoxigraph terms,
Oxigraph's extend (one transaction), then the facts read back (_fact_rows)."""
import time, tempfile, gc
from pathlib import Path
import pyoxigraph as ox
from bt_robot.builders import household_graph, open_kb
from bt_robot.ontology import default_ontology
from bt_robot.kb.records import Fact
thor = household_graph(); triples = thor["train"][:786]
onto = default_ontology()
d = Path(tempfile.mkdtemp(dir="/tmp/start8"))
kb = open_kb(d, onto)
gc.freeze()
facts = [Fact(h, r, t, "prior", session=0) for h, r, t in triples]
t0 = time.perf_counter()
quads = []
for f in facts: quads += kb._fact_quads(f)[1]
t1 = time.perf_counter()
b = kb._backend; tm = b._term
oq = [ox.Quad(tm(s), tm(p), tm(o), tm(g)) for s, p, o, g in quads]
t2 = time.perf_counter()
b.ox.extend(oq)
t3 = time.perf_counter()
rows = kb._fact_rows()
t4 = time.perf_counter()
print(f"{len(facts)} facts, {len(quads)} quads: build {t1-t0:.4f} s, to pyoxigraph terms {t2-t1:.4f} s, extend {t3-t2:.4f} s; _fact_rows {len(rows)} rows {t4-t3:.4f} s")
kb.close()
