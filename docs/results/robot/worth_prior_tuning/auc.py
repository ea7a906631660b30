import json, glob, math, collections
import numpy as np
from sklearn.metrics import roc_auc_score
from sklearn.linear_model import LogisticRegression
rows=[]
for f in sorted(glob.glob('/tmp/s13/diag3/s*.jsonl')):
    seen=set()
    for l in open(f):
        d=json.loads(l); k=(d['session'],d['look'],d['head'],d['rel'])
        if k in seen: continue
        seen.add(k); d['seed']=f; rows.append(d)
print(len(rows))
y=np.array([r['left']>0 for r in rows])
def feat(r):
    m=min(max(r['mass'],1e-6),1-1e-6); b=min(max(r['best'],1e-6),1-1e-6)
    return [math.log(m/(1-m)), math.log(b/(1-b)), r['known']>0, r['told']>0, math.log(r['n_open']), r['withheld']]
for name, sub in [('all', lambda r: True), ('known', lambda r: r['known']>0), ('none', lambda r: r['known']==0), ('told', lambda r: r['told']>0)]:
    idx=[i for i,r in enumerate(rows) if sub(r)]
    yy=y[idx]
    print(name, len(idx), 'base rate', yy.mean().round(3), 'AUC pays', round(roc_auc_score(yy,[rows[i]['pays'] for i in idx]),3),
          'mass', round(roc_auc_score(yy,[rows[i]['mass'] for i in idx]),3), 'best', round(roc_auc_score(yy,[rows[i]['best'] for i in idx]),3))
# per relation, known
by=collections.defaultdict(list)
for i,r in enumerate(rows): by[(r['rel'], r['known']>0)].append(i)
for k,idx in sorted(by.items()):
    yy=y[idx]
    if yy.min()==yy.max(): print(k,len(idx),yy.mean().round(2)); continue
    print(k, len(idx), 'rate', yy.mean().round(2), 'AUC mass', round(roc_auc_score(yy,[rows[i]['mass'] for i in idx]),3), 'best', round(roc_auc_score(yy,[rows[i]['best'] for i in idx]),3), 'told-auc', round(roc_auc_score(yy,[rows[i]['told']>0 for i in idx]),3))
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.model_selection import GroupKFold
rels=sorted({r['rel'] for r in rows})
def X(r, extra):
    v=[0.0]*(2*len(rels)); v[rels.index(r['rel'])*2+(r['known']>0)]=1.0
    if extra:
        m=min(max(r['mass'],1e-6),1-1e-6); b=min(max(r['best'],1e-6),1-1e-6)
        v+= [r['known'], r['told'], math.log(m/(1-m)), math.log(b/(1-b)), r['n_open'], r['session']]
    return v
groups=[r['seed'] for r in rows]
for extra in (False, True):
    Xa=np.array([X(r,extra) for r in rows])
    pred=np.zeros(len(rows))
    for tr,te in GroupKFold(4).split(Xa,y,groups):
        m=HistGradientBoostingClassifier(max_iter=200, learning_rate=0.05).fit(Xa[tr],y[tr]); pred[te]=m.predict_proba(Xa[te])[:,1]
    print('extra' if extra else 'rel x known', 'AUC', round(roc_auc_score(y,pred),3))
def X2(r, which):
    v=[0.0]*(2*len(rels)); v[rels.index(r['rel'])*2+(r['known']>0)]=1.0
    m=min(max(r['mass'],1e-6),1-1e-6); b=min(max(r['best'],1e-6),1-1e-6)
    f={'known':r['known'],'told':r['told'],'mass':math.log(m/(1-m)),'best':math.log(b/(1-b)),'n_open':r['n_open'],'session':r['session']}
    return v+[f[w] for w in which]
for which in (['known'],['known','told'],['mass','best'],['mass','best','known','told'],['session'],['n_open']):
    Xa=np.array([X2(r,which) for r in rows]); pred=np.zeros(len(rows))
    for tr,te in GroupKFold(4).split(Xa,y,groups):
        m=HistGradientBoostingClassifier(max_iter=200, learning_rate=0.05).fit(Xa[tr],y[tr]); pred[te]=m.predict_proba(Xa[te])[:,1]
    print(which, 'AUC', round(roc_auc_score(y,pred),3))
print('--- class-level')
def X3(r, which):
    v=[0.0]*(2*len(rels)); v[rels.index(r['rel'])*2+(r['known']>0)]=1.0
    m=min(max(r['mass'],1e-6),1-1e-6); b=min(max(r['best'],1e-6),1-1e-6)
    f={'known':r['known'],'told':r['told'],'mass':math.log(m/(1-m)),'best':math.log(b/(1-b)),'hc':r['hc'],'hu':r['hu'],'ha':r['ha']}
    return v+[f[w] for w in which]
for which in (['hc','hu','ha'],['known','told','hc','hu','ha'],['known','told','mass','best','hc','hu','ha']):
    Xa=np.array([X3(r,which) for r in rows]); pred=np.zeros(len(rows))
    for tr,te in GroupKFold(4).split(Xa,y,groups):
        m=HistGradientBoostingClassifier(max_iter=200, learning_rate=0.05).fit(Xa[tr],y[tr]); pred[te]=m.predict_proba(Xa[te])[:,1]
    print(which, 'AUC', round(roc_auc_score(y,pred),3))
