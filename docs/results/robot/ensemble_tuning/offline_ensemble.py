import json, sys, numpy as np, torch, dataclasses
sys.path.insert(0,'/work/wt/exp')
from pathlib import Path
from bt_robot.config import load_config
from bt_robot.exam import read_exam, truth_filter
from bt_robot.kge.triples import load_tsv
from bt_robot.paths import THOR_U_DIR
from bt_robot.builders import prior_subset, robot_kge_config
from bt_robot.world import load_scene
from bt_robot.world.scene import resolve_scene
from bt_robot.kge import ContinualLearner
from bt_robot.ontology import default_ontology
from bt_robot.kge.evaluation import rank_triples, FilterIndex
K=int(sys.argv[1])
class Ens:
    def __init__(s, ms): s.ms=ms
    def score_tails(s, h, r): return sum(torch.log_softmax(m.score_tails(h, r),1) for m in s.ms)/len(s.ms)
    def score_heads(s, t, r): return sum(torch.log_softmax(m.score_heads(t, r),1) for m in s.ms)/len(s.ms)
for run in sys.argv[2:]:
    d=Path(run); cfg=load_config(d/'config.toml'); exam=read_exam(d/'exam')
    spec=load_scene(resolve_scene(cfg.scene)); train=load_tsv(THOR_U_DIR/'train.tsv')
    prior=prior_subset(train,cfg.prior_share); known=set(train)|spec.class_facts()
    facts=[json.loads(l) for l in open(d/'facts.jsonl')]
    taught=[(f['head'],f['relation'],f['tail']) for f in facts if f.get('new')]
    filt=sorted(truth_filter(known, exam)); tr=sorted(set(prior)|set(taught))
    Ls=[]; single=[]
    for k in range(K):
        kc=robot_kge_config(cfg); kc=dataclasses.replace(kc, seed=kc.seed+1000*k, ensemble=1)
        L=ContinualLearner(kc); onto=default_ontology()
        L.add_relations(sorted(onto.relations)); L.add_entities(sorted(onto.entities))
        L.learn_session(tr, valid=list(exam.valid), filter_triples=filt, progress=None)
        V=set(L.entities); home=[t for t in exam.home if t[0] in V and t[2] in V]
        single.append(float(L.evaluate(home, filt).mrr)); Ls.append(L)
    L0=Ls[0]
    ids=L0._ids(home); fi=FilterIndex(np.concatenate([L0._filter_ids(filt), ids]))
    for m in Ls: m.model.eval()
    with torch.no_grad():
        hr, trk = rank_triples(Ens([m.model for m in Ls]), ids, fi)
    ens=float(np.mean(np.concatenate([1/hr,1/trk])))
    print(run, 'singles', np.round(single,3), 'sd', round(float(np.std(single,ddof=1)),3), 'mean', round(float(np.mean(single)),3), 'ensemble', round(ens,3), flush=True)
