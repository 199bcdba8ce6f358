"""The near-wall tables of docs/validation/near-wall.md from the record's files.

    python3 docs/records/near-wall/table.py docs/records/near-wall > docs/records/near-wall/table.md

Reads B3.csv / B3.jsonl and B3star.csv / B3star.jsonl (`helisim sweep` over placement.offset with
`solver.motion = "free"`) and convergence.txt (docs/records/convergence/preset_convergence.py).
"""
import csv, json, math, os, sys

d = sys.argv[1]
channels = [('B3', 'channel 1', 1.8), ('B3star', 'channel 2', 1.2)]
BODY = 0.79

for name, channel, radius in channels:
    rows = list(csv.DictReader(open(os.path.join(d, f'{name}.csv'))))
    runs = {}
    for line in open(os.path.join(d, f'{name}.jsonl')):
        r = json.loads(line)
        runs[r['fingerprint']] = r
    robot = rows[0]['case'].split(' ')[0]
    phases = max(int(r['phases']) for r in rows)
    print(f'### {robot} in {channel} (radius {radius}), coarse preset, {phases} tail phases off the axis\n')
    print('| offset | body-wall gap | U* (phase range) | Omega* (phase range) | Q* | free U_z* | free U_y* '
          '| tetrahedra | DOFs | time s | peak MB | largest flux imbalance | target misses |')
    print('|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|')
    rows.sort(key=lambda r: float(r['placement.offset']))
    for row in rows:
        r = runs[row['fingerprint']]
        off = float(row['placement.offset'])
        flux = max(abs(p['flux_imbalance']) for p in r['per_phase'])
        misses = sum(len(p['target_misses']) for p in r['per_phase'])
        six = r.get('six_dof') or {}
        v = six.get('velocity_star', [math.nan] * 3)
        print(f'| {off:g} | {radius - BODY - off:.2f} '
              f'| {float(row["U_star"]):.5f} ({float(row["U_star_min"]):.5f}..{float(row["U_star_max"]):.5f}) '
              f'| {float(row["Omega_star"]):.4f} ({float(row["Omega_star_min"]):.4f}..{float(row["Omega_star_max"]):.4f}) '
              f'| {float(row["Q_star"]):.5f} | {v[2]:+.5f} | {v[1]:+.5f} '
              f'| {int(row["tets"])} | {int(row["dofs"])} | {float(row["total_seconds"]):.0f} '
              f'| {float(row["peak_rss_mb"]):.0f} | {flux:.1e} | {misses} |')
    print()

path = os.path.join(d, 'convergence.txt')
if os.path.exists(path):
    print('### Mesh convergence of B3 0.11 from the wall (tail phase 0)\n')
    print('```text')
    print(open(path).read().rstrip())
    print('```')
