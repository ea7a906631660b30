p='bt_robot/tree/phases.py'
s=open(p).read()
old='''    source = embedding_group(ctx)
    return Guess(head, rel.name, best, float(probs[best]), _asked_as(ask, source), det_id, det.instance, findable,
                 ask)'''
new='''    source = embedding_group(ctx)
    import os
    if os.environ.get("BT_GUESS_LOG"):
        import json
        srt = sorted(probs.values(), reverse=True)
        with open(os.environ["BT_GUESS_LOG"], "a") as f:
            f.write(json.dumps({"session": ctx.learner.session, "head": head, "rel": rel.name, "tail": best,
                                "p": float(probs[best]), "open_mass": float(sum(probs[t] for t in open_)),
                                "second": float(max((probs[t] for t in open_ if t != best), default=0.0)),
                                "known": len(known), "form": str(ask.form) if ask else None,
                                "pays": ask.pays if ask else None, "confirm": ask.confirm if ask else None,
                                "true": bool(getattr(ctx.human, "truth", None) and ctx.human.truth.holds(head, rel.name, best)),
                                "withheld": bool(getattr(ctx.human, "truth", None) and best in ctx.human.truth.withheld_tails(head, rel.name)),
                                "left": findable}) + "\\n")
    return Guess(head, rel.name, best, float(probs[best]), _asked_as(ask, source), det_id, det.instance, findable,
                 ask)'''
assert old in s
open(p,'w').write(s.replace(old,new))
