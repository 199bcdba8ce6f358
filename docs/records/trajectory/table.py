"""The trajectory table of docs/methods/trajectory.md from the record's CSV files.

    python3 docs/records/trajectory/table.py docs/records/trajectory > docs/records/trajectory/table.md
"""
import csv, json, math, os, sys

d = sys.argv[1]
run = json.load(open(os.path.join(d, 'B3star-run.json')))
print('| trajectory | steps | start (y, z) | end (y, z) | largest distance from the start | mean u_x over the last revolution '
      '| wall clearance (min) | contacts | tetrahedra | s per step (mean) |')
print('|---|---:|---|---|---:|---:|---:|---:|---:|---:|')
for name, label in [('B3star', 'B3* centred, weightless'), ('B3star-heavy', 'B3* centred, body density 1400'),
                    ('B3-pusher', 'B3 0.4 off the axis, pusher'), ('B3-puller', 'B3 0.4 off the axis, puller')]:
    rows = list(csv.DictReader(open(os.path.join(d, f'{name}.csv'))))
    f = lambda r, k: float(r[k])
    y0, z0 = f(rows[0], 'y'), f(rows[0], 'z')
    far = max(math.hypot(f(r, 'y') - y0, f(r, 'z') - z0) for r in rows)
    last = [r for r in rows[:-1] if f(r, 't') >= f(rows[-1], 't') - 1.0 - 1e-9]
    ux = sum(f(r, 'u_x') for r in last) / len(last)
    tets = sorted(int(r['tets']) for r in rows)
    print(f'| {label} | {len(rows)} | ({y0:+.4f}, {z0:+.4f}) | ({f(rows[-1], "y"):+.4f}, {f(rows[-1], "z"):+.4f}) '
          f'| {far:.4f} | {ux:.5e} | {min(f(r, "wall_clearance") for r in rows):.4f} '
          f'| {sum(int(r["contact"]) for r in rows)} | {tets[0]}-{tets[-1]} '
          f'| {sum(f(r, "seconds") for r in rows) / len(rows):.1f} |')
print()
print(f'`helisim run` of B3* at the same preset: U* = {run["U_star"]:.5e} ({run["tets"]} tetrahedra, '
      f'{run["dofs"]} DOFs).')
