import json, sys
import bt_robot.tree.estimates as e
seed, out = sys.argv[1], sys.argv[2]
log = open(f"{out}/ranks_s{seed}.jsonl", "w")
orig = e.named_rank
def named_rank(ctx, head, relation, tail, known):
    r = orig(ctx, head, relation, tail, known)
    if r is not None:
        cands = [c for c in e.candidates(ctx, relation) if c not in known or c == tail]
        probs = ctx.learner.tail_probabilities(head, relation.name, candidates=cands)
        log.write(json.dumps({"head": head, "rel": relation.name, "tail": tail, "rank": r[0], "n": r[1],
                              "p": probs[tail], "pmax": max(probs.values()), "known": len(known),
                              "psum": sum(probs.values())}) + "\n"); log.flush()
    return r
e.named_rank = named_rank
from bt_robot.cli import main
cfg = f"{out}/cfg.toml"
open(cfg, "w").write("[run]\nhuman_error_rate = 0.1\n")
sys.exit(main(["run", "--no-render", "--seed", seed, "--sessions", "3", "--config", cfg, "--run-dir", f"{out}/run_s{seed}"]))
