"""After a fleet with ``--serve``: is every confirmed fact in the shared graph once, and nothing else?

Reads each home's KB (read-only) and the stopped server's store directory (read-only), and
counts the general facts lost (confirmed in a home, not shared; where a home keeps things is
never shared), doubled (a record more than once, or in
more than one graph), extra (shared, confirmed nowhere), the contributions missing, and any
experience found on the server.
"""

from __future__ import annotations

import json
from pathlib import Path

from bt_robot.fleet.shared import SHARED_GRAPH, is_general

BT = "https://w3id.org/bt-robot/ns#"


def audit(run_dir: Path) -> dict:
    """The counts above for the fleet in ``run_dir`` (its server stopped)."""
    import pyoxigraph as ox

    from bt_robot.kb import KnowledgeBase
    from bt_robot.kb.terms import fact_iri

    fleet = json.loads((run_dir / "fleet.json").read_text())
    want: dict[str, set] = {}
    contributions_want = 0
    for i in range(int(fleet["homes"]) + int(fleet.get("join", 0))):
        with KnowledgeBase.open(run_dir / f"home_{i}" / "kb", read_only=True) as kb:
            for s in range(1, int(fleet["sessions"]) + 1):
                facts = [f for f in kb.confirmed_in_session(s) if is_general(f.relation)]  # places stay home
                keys = {(f.head, f.relation, f.tail, f.source, f.question_id) for f in facts}
                contributions_want += len(keys)
                for f in facts:
                    want.setdefault(str(fact_iri(f.head, f.relation, f.tail, f.source)), set()).add(i)
    store = ox.Store.read_only(str(run_dir / "server" / "oxigraph"))

    def rows(text: str) -> list:
        return list(store.query(f"PREFIX bt: <{BT}> " + text))  # type: ignore[arg-type]

    g = f"<{SHARED_GRAPH}>"
    heads: dict[str, int] = {}
    for r in rows(f"SELECT ?f (COUNT(?h) AS ?n) WHERE {{ GRAPH {g} {{ ?f a bt:Fact ; bt:head ?h }} }} GROUP BY ?f"):
        heads[r["f"].value] = int(r["n"].value)
    graphs = {r["f"].value: int(r["n"].value) for r in rows(
        "SELECT ?f (COUNT(DISTINCT ?gr) AS ?n) WHERE { GRAPH ?gr { ?f a bt:Fact } } GROUP BY ?f")}
    contributions = int(rows(f"SELECT (COUNT(DISTINCT ?c) AS ?n) WHERE {{ GRAPH {g} {{ ?c a bt:Contribution }} }}")[0]["n"].value)
    observations = int(rows("SELECT (COUNT(?o) AS ?n) WHERE { GRAPH ?gr { ?o a <http://www.w3.org/ns/sosa/Observation> } }")[0]["n"].value)
    other_graphs = sorted({q.graph_name.value if isinstance(q.graph_name, ox.NamedNode) else str(q.graph_name)
                           for q in store.quads_for_pattern(None, None, None)}
                          - {str(SHARED_GRAPH), "https://w3id.org/bt-robot/graph/claims"})
    return {
        "confirmed_distinct": len(want), "confirmed_in_several_homes": sum(len(h) > 1 for h in want.values()),
        "shared_records": len(heads),
        "lost": sorted(set(want) - set(heads)), "extra": sorted(set(heads) - set(want)),
        "doubled": sorted(f for f in heads if heads[f] != 1 or graphs.get(f, 0) != 1),
        "contributions": contributions, "contributions_expected": contributions_want,
        "observations_on_server": observations, "other_graphs_on_server": other_graphs,
    }
