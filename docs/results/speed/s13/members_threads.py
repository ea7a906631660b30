"""The ensemble's session 2 from the seeded run's session-1 checkpoint: the members one after another
(as learn_session does) against members trained in threads; same tables?"""
import json, sys, time, threading, statistics
import torch
from bt_robot.kge.learner import ContinualLearner
R = "/tmp/speed13/runs/r0"
train = sorted({(f["head"], f["relation"], f["tail"]) for f in map(json.loads, open(R + "/facts.jsonl")) if f["session"] == 2 and f["source"].startswith("human")})
def members():
    l = ContinualLearner.load(R + "/model/session_1")
    for m in [l] + l.others: m.config.epochs = 8; m.config.valid_scope = "session"
    return l
def seq():
    l = members(); t = time.perf_counter()
    l.learn_session(train)
    return time.perf_counter() - t, l
def par(nthreads):
    l = members(); ms = [l] + l.others; others = l.others; l.others = []
    t = time.perf_counter()
    groups = [ms[i::nthreads] for i in range(nthreads)]
    def job(g):
        for m in g: m.learn_session(train)
    th = [threading.Thread(target=job, args=(g,)) for g in groups[1:]]
    for x in th: x.start()
    job(groups[0])
    for x in th: x.join()
    dt = time.perf_counter() - t; l.others = others
    return dt, l
def tables(l):
    return [{n: p.detach().clone() for n, p in m.model.named_parameters()} for m in [l] + l.others]
ref = tables(seq()[1])
res = {"seq": [], "par2": [], "par3": []}
for rnd in range(5):
    for k, f in (("seq", seq), ("par2", lambda: par(2)), ("par3", lambda: par(3))):
        dt, l = f(); res[k].append(dt)
        same = all(torch.equal(a[n], b[n]) for a, b in zip(ref, tables(l)) for n in a)
        if not same: print(k, "DIFFERENT tables")
for k, v in res.items():
    print(k, f"min {min(v):.3f} median {statistics.median(v):.3f} max {max(v):.3f} s")
