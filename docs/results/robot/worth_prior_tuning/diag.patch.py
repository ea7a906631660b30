import re
p='bt_robot/tree/rules.py'
s=open(p).read()
s=s.replace('''    return _most_worth(ctx, head, _gain_asks(ctx, det, options))
''','''    asks = _gain_asks(ctx, det, options)
    import os
    if os.environ.get("BT_GAIN_LOG"):
        _diag(ctx, head, asks)
    return _most_worth(ctx, head, asks)


_PRIOR: set = set()


def _diag(ctx, head, asks):
    import json, os
    from bt_robot.tree.estimates import candidates
    if not _PRIOR:
        _PRIOR.update((h, r, t) for h, r, t, *_ in ctx.kb.fact_rows(sources=["prior"]))
    truth = getattr(ctx.human, "truth", None)
    with open(os.environ["BT_GAIN_LOG"], "a") as f:
        for o in asks:
            r = o.relation.name
            probs = ctx.learner.tail_probabilities(head, r, candidates=candidates(ctx, o.relation))
            openp = [probs.get(t, 0.0) for t in o.tails]
            told = sum(1 for t in o.known if (head, r, t) not in _PRIOR)
            left = len(truth.tails(head, r) - o.known) if truth is not None else None
            f.write(json.dumps({"look": int(ctx.counters.get("looks", 0)), "session": ctx.learner.session,
                                "head": head, "rel": r, "known": len(o.known), "told": told, "n_open": len(o.tails),
                                "mass": sum(openp), "best": max(openp, default=0.0), "pays": o.ask.pays, "confirm": o.ask.confirm,
                                "value": o.ask.value, "form": str(o.ask.form), "left": left,
                                "withheld": len(truth.withheld_tails(head, r)) if truth is not None else None}) + "\\n")
''')
open(p,'w').write(s)
