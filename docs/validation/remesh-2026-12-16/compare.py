"""Change of the coarse rigid-helix records after 2026-12-16's interior re-meshing (flips, smoothing).

    python3 docs/validation/remesh-2026-12-16/compare.py

results.jsonl here: `helisim sweep cases/channel1-center cases/channel2-center cases/channel1-offcenter --preset
coarse --phases 4 --out DIR` with the new mesher (1417 s for the 31 cases on the idle 2 cores, 3.5 GB peak).
"""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
new={}
for l in open(os.path.join(HERE, 'results.jsonl')):
    if l.strip():
        d=json.loads(l); new[(d['set'],d['case'])]=d
for f in ['channel1-center','channel2-center','channel1-offcenter']:
    old=[json.loads(l) for l in open(os.path.join(HERE, '..', f'{f}-coarse.jsonl')) if l.strip()]
    du=[];dw=[];dq=[];tt=[]
    for o in old:
        n=new.get((o['set'],o['case']))
        if not n: continue
        du.append(100*(n['U_star']-o['U_star'])/o['U_star']); dw.append(100*(n['Omega_star']-o['Omega_star'])/o['Omega_star']); dq.append(100*(n['Q_star']-o['Q_star'])/o['Q_star'])
        tt.append(n.get('total_seconds',0))
    print(f, len(du), f"U {min(du):+.2f}..{max(du):+.2f} %  Omega {min(dw):+.2f}..{max(dw):+.2f} %  Q {min(dq):+.2f}..{max(dq):+.2f} %  time {min(tt):.0f}-{max(tt):.0f} s sum {sum(tt):.0f}")
