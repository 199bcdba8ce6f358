"""Per-robot tables of the benchmark for docs/validation/README.md, from the benchmark's own files.

    python3 docs/records/benchmark/tables.py comparison.csv summary.csv > tables.md

One table per CFD set: helisim's U*, Omega*, Q* beside COMSOL's (both in helisim's signs, as
comparison.csv holds them) and the measured speed, the relative differences, and the mesh,
time and memory of each case.
"""
import csv, sys
from collections import defaultdict

comparison, summary = sys.argv[1], sys.argv[2]
rows = list(csv.DictReader(open(comparison)))
runs = {(r['set'], r['case']): r for r in csv.DictReader(open(summary))}
value = {}
ref = defaultdict(dict)
for r in rows:
    if r['model'].startswith('helisim RFT'):
        continue
    key = (r['set'], r['case'])
    value[key + (r['quantity'],)] = float(r['helisim'])
    ref[key][(r['reference_series'], r['quantity'])] = (float(r['reference_value']), float(r['rel_diff_pct']))

sets = ['channel1-center', 'channel1-offcenter', 'channel2-center']
for s in sets:
    cases = [c for (t, c) in runs if t == s]
    if not cases:
        continue
    print(f'### {s}\n')
    print('| robot | U* | COMSOL | diff | Omega* | COMSOL | diff | Q* | COMSOL | diff | U* vs experiment '
          '| tetrahedra | DOFs | wall [s] | peak [MB] |')
    print('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|')
    for c in cases:
        run = runs[(s, c)]
        cells = [c]
        for q, fmt in [('U_star', '{:.4e}'), ('Omega_star', '{:.4f}'), ('Q_star', '{:.3e}')]:
            v = value.get((s, c, q), float(run[q]))
            cells.append(fmt.format(v))
            cv = ref[(s, c)].get(('COMSOL', q))
            cells += [fmt.format(cv[0]), f'{cv[1]:+.1f} %'] if cv else ['-', '-']
        e = ref[(s, c)].get(('experiment', 'U_star'))
        cells.append(f'{e[1]:+.1f} %' if e else '-')
        cells += [run['tets'], run['dofs'], f"{float(run['total_seconds']):.0f}", f"{float(run['peak_rss_mb']):.0f}"]
        print('| ' + ' | '.join(cells) + ' |')
    print()
