"""Compare a sweep (FOLDER/results.jsonl; made for the tail-shell sweeps) with the standard records.

    python3 docs/validation/shell_compare.py docs/validation/shell-2026-12-17
    python3 docs/validation/shell_compare.py SWEEP -wave RECORDS_DIR

The optional second argument is the records' suffix (`-wave`: the travelling-wave records), the
third the folder holding `<set>-standard<suffix>.jsonl` (default: this script's folder), e.g. one
written by `git show COMMIT:docs/validation/<set>-standard-wave.jsonl > DIR/...`.
"""
import json, os, statistics, sys

here = sys.argv[1]
suffix = sys.argv[2] if len(sys.argv) > 2 else ''
root = sys.argv[3] if len(sys.argv) > 3 else os.path.dirname(os.path.abspath(__file__))
shell = {}
for line in open(os.path.join(here, 'results.jsonl')):
    r = json.loads(line)
    shell[(r['set'], r['case'])] = r
rows=[]
for s in ['channel1-center','channel2-center','channel1-offcenter']:
    rec={}
    for l in open(os.path.join(root, f'{s}-standard{suffix}.jsonl')):
        r=json.loads(l); rec[r['case']]=r
    for (ss, case), r in sorted(shell.items()):
        if ss != s:
            continue
        o = rec[case]
        rows.append((s,r['case'],o['tets'],r['tets'],[r[k]/o[k]-1 for k in ['U_star','Omega_star','Q_star']]))
print("| set | case | tetrahedra (isotropic -> shell) | U* | Omega* | Q* |")
print("|---|---|---|---:|---:|---:|")
for s,c,ot,nt,d in rows:
    cc = c.replace('*', '\\*')
    print(f"| {s} | {cc} | {ot} -> {nt} | {d[0]*100:+.2f} % | {d[1]*100:+.2f} % | {d[2]*100:+.2f} % |")
for i,k in enumerate(['U*','Omega*','Q*']):
    v=[x[4][i] for x in rows]; print(k, f"{min(v)*100:+.2f}..{max(v)*100:+.2f} %, mean {statistics.mean(v)*100:+.2f} %")
print(len(rows),'cases; tets', min(x[3] for x in rows), max(x[3] for x in rows), 'iso', min(x[2] for x in rows), max(x[2] for x in rows), 'shell over 120k', sum(x[3]>120000 for x in rows), 'iso over 120k', sum(x[2]>120000 for x in rows))
steps = [n for r in shell.values() for n, _ in r.get('solves', [])]
if steps:
    print(f"refinement steps per solve {min(steps)}-{max(steps)}")
