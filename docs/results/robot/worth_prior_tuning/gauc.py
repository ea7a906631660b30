import json, glob, collections, numpy as np
from sklearn.metrics import roc_auc_score
rows=[json.loads(l) for f in sorted(glob.glob('/tmp/s13/g/s*.jsonl')) for l in open(f)]
print(len(rows), collections.Counter(r['form'] for r in rows))
y=np.array([r['true'] for r in rows]); p=np.array([r['p'] for r in rows])
print('P(true)', y.mean().round(3), 'AUC p', round(roc_auc_score(y,p),3), 'withheld share', np.mean([r['withheld'] for r in rows]).round(3))
for lo,hi in [(0,.1),(.1,.2),(.2,.3),(.3,.4),(.4,.5),(.5,.6),(.6,.7),(.7,.8),(.8,.9),(.9,1.01)]:
    idx=(p>=lo)&(p<hi)
    if idx.sum(): print(f'p in [{lo},{hi}) n={idx.sum()} true {y[idx].mean():.2f} withheld {np.mean([r["withheld"] for r,i in zip(rows,idx) if i]):.2f} left {np.mean([bool(r["left"]) for r,i in zip(rows,idx) if i]):.2f}')
for k in ('known',):
  for kv in (0,1):
    idx=np.array([(r['known']>0)==kv for r in rows])
    print('known>0' if kv else 'known=0', idx.sum(), 'true', y[idx].mean().round(2), 'AUC', round(roc_auc_score(y[idx],p[idx]),3))
by=collections.defaultdict(list)
for i,r in enumerate(rows): by[r['rel']].append(i)
for k,idx in sorted(by.items()):
    if len(set(y[idx]))>1: print(k,len(idx),'true',y[idx].mean().round(2),'AUC',round(roc_auc_score(y[idx],p[idx]),3))
