"""The page's SPARQL handler (bt_robot.kb.safety.PageQueries, which the Chat tab's box calls) fed queries built
to walk around its guard, on a run's KB opened read-only: python review_page_queries_s16.py RUN_DIR"""
import sys, time
from bt_robot.kb import KnowledgeBase
from bt_robot.kb.safety import PageQueries
from bt_robot.ontology import default_ontology
kb = KnowledgeBase.open(sys.argv[1] + "/kb", default_ontology(), read_only=True)
pq = PageQueries(kb)
qs = [
 "SELECT * { SERVICE<http://10.0.0.1/> { ?s ?p ?o } }",
 "SELECT * { SeRvIcE <http://10.0.0.1/> { ?s ?p ?o } }",
 "SELECT * { \\U00000053ERVICE <http://10.0.0.1/> { ?s ?p ?o } }",
 "PREFIX x: <http://10.0.0.1/> SELECT * { SERVICE x: { ?s ?p ?o } }",
 "SELECT * { ?s ?p ?o } ; INSERT DATA { <a> <b> <c> }",
 "INSERT DATA { <a> <b> <c> }",
 "LOAD <file:///etc/passwd>",
 "SELECT * { GRAPH ?g { ?a ?b ?c . ?d ?e ?f . ?g2 ?h ?i . ?j ?k ?l } }",
 "SELECT * {" + " { " * 200 + "?s ?p ?o" + " } " * 200 + "}",
 "SELECT * { ?s ?p '" + "x" * 200000 + "' }",
 "<script>alert(1)</script>",
 "",
 "SELECT (COUNT(*) AS ?n) { GRAPH ?g { ?s ?p ?o } }",
]
for q in qs:
    t0 = time.perf_counter()
    out = pq(q)
    print(f"> {q[:90]}{'...' if len(q) > 90 else ''}\n  ({time.perf_counter() - t0:.2f} s) {out[:160]!r}")
kb.close()
