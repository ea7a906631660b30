"""KnowledgeBase.answers' fact look-up on a copy of a seeded run's KB: every fact read (main) against
each linked fact read by its node (this branch), the same facts."""
import shutil, sys, time
from rdflib import Literal, URIRef
from bt_robot.kb import queries as Q
from bt_robot.kb.knowledge_base import KnowledgeBase
from bt_robot.kb.terms import fact_iri
src = sys.argv[1]  # a finished run's kb directory
shutil.rmtree("/tmp/speed13/kbq", ignore_errors=True); shutil.copytree(src, "/tmp/speed13/kbq")
kb = KnowledgeBase.open("/tmp/speed13/kbq")
for s in (1, 2, None):
    rows = kb._select(Q.ANSWERS, session=None if s is None else Literal(s))
    fs = sorted({str(r[13]) for r in rows if r[13] is not None})
    t = time.perf_counter(); every = {str(fact_iri(f.head, f.relation, f.tail, f.source)): f for f in kb._facts()}; t1 = time.perf_counter()
    one = {str(fact_iri(f.head, f.relation, f.tail, f.source)): f for n in fs for f in kb._facts(f=URIRef(n))}; t2 = time.perf_counter()
    same = all(every.get(n) == one.get(n) for n in fs)
    print(f"session {s}: {len(rows)} answer rows, {len(fs)} facts linked; every fact ({len(every)}) {1e3*(t1-t):.1f} ms, "
          f"each linked one by its node {1e3*(t2-t1):.1f} ms; the same facts: {same}")
