"""A KB on disk makes its rdflib Dataset when it is first used, with the KB's prefixes bound on it."""

from bt_robot.kb import KnowledgeBase
from bt_robot.kb.terms import ALL_PREFIXES


def test_the_dataset_is_made_at_its_first_use_with_the_prefixes_bound(tmp_path):
    with KnowledgeBase.open(tmp_path / "kb") as kb:
        kb.begin_session(1)
        assert kb.add_prior([("mug.o", "ObjInRoom", "kitchen.r")]) == 1
        assert kb.count_facts(source="prior") == 1
        backend = kb._backend
        assert backend._dataset is None  # the KB's own reads and writes went to pyoxigraph
        rows = kb.query("SELECT ?t WHERE { GRAPH ?g { ent:mug.o bt:ObjInRoom ?t } }").rows  # prefixes bound
        assert [str(r[0]) for r in rows] == [ALL_PREFIXES["ent"] + "kitchen.r"]
        assert backend._dataset is not None and kb.dataset is backend._dataset  # made once
        bound = {p: str(ns) for p, ns in kb.dataset.namespaces()}
        assert all(bound.get(p) == ns for p, ns in ALL_PREFIXES.items())
