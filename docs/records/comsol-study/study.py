"""The set-up study of docs/validation/comsol.md: each reading of the thesis' COMSOL model, one at a
time and then combined, on B3, A2, D3 (channel 1 centre), B3* (channel 2 centre) and B3 off the axis,
against COMSOL's tables.

    python3 docs/records/comsol-study/study.py run OUT [--preset standard] [--jobs 2]
    python3 docs/records/comsol-study/study.py table OUT/results.jsonl > table.md

`run` writes one case file per case and reading into OUT/cases/ (the case's own file with the
reading's fields set) and runs them with `helisim sweep ... --jobs J --out OUT` (resumable: an
interrupted study continues where it stopped). `table` prints, per case, U*, Omega*, Q* of each
reading, their differences from COMSOL (columns and signs from cases/reference/tables.csv) and
the change of U* from the baseline reading, with each run's tetrahedra (of one tail phase), DOFs,
wall time and peak memory.
"""
import argparse, csv, json, os, subprocess, sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
CASES = [
    ('channel1-center', 'B3'), ('channel1-center', 'A2'), ('channel1-center', 'D3'),
    ('channel2-center', 'B3star'), ('channel1-offcenter', 'B3'),
]
# Each reading: a label and the fields it sets (TOML values as written in a case file).
READINGS = [
    ('baseline', []),
    ('travelling wave', [('solver', 'tail_model', '"travelling-wave"')]),
    ('closed ends', [('channel', 'ends', '"closed"')]),
    ('swimmer 5 from the inlet', [('placement', 'axial', '-15.6')]),
    ("channel 30 long (the experiments' tube)", [('channel', 'length', '30.0')]),
    ('channel 100 long', [('channel', 'length', '100.0')]),
    ('tail rate relative to the body', [('solver', 'tail_rate', '"relative"')]),
    ('body 3.21 long in all', [('body', 'cylinder_length', '2.42')]),
    ('tail 4.8 along the wire', [('tail', 'length_is', '"arc"')]),
    ('no tail shell', [('mesh', 'shell', 'false')]),
    ('sharper root ramp (s0 = 0.1, no shell)', [('tail', 'envelope_width', '0.1'), ('mesh', 'shell', 'false')]),
    ('coarse body mesh (COMSOL: 6 points around)', [('mesh', 'body_size', '0.8')]),
    ('coarse tail and body mesh (tail 0.08, body 0.8)', [('mesh', 'tail_size', '0.08'), ('mesh', 'body_size', '0.8')]),
    ('relative rate + travelling wave', [('solver', 'tail_rate', '"relative"'), ('solver', 'tail_model', '"travelling-wave"')]),
]
COMSOL = {'channel1-center': 'comsol_channel1_center', 'channel2-center': 'comsol_channel2_center',
          'channel1-offcenter': 'comsol_channel1_offcenter'}


def set_field(text, section, key, value):
    """`text` with `key = value` in `[section]` (the line replaced, or added under the header)."""
    lines = text.split('\n')
    start = next(i for i, l in enumerate(lines) if l.split('#')[0].strip() == f'[{section}]')
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith('[')), len(lines))
    for i in range(start + 1, end):
        if lines[i].split('=')[0].strip() == key and not lines[i].lstrip().startswith('#'):
            lines[i] = f'{key} = {value}'
            return '\n'.join(lines)
    lines.insert(start + 1, f'{key} = {value}')
    return '\n'.join(lines)


def run(a):
    os.makedirs(os.path.join(a.out, 'cases'), exist_ok=True)
    files = []
    for set_name, robot in CASES:
        text = open(os.path.join(ROOT, 'cases', set_name, robot + '.toml')).read()
        for k, (label, fields) in enumerate(READINGS):
            t = text
            for section, key, value in fields:
                t = set_field(t, section, key, value)
            name = robot.replace('star', '*')
            t = set_field(t, 'case', 'name', json.dumps(f'{name} [{label}]'))
            t = set_field(t, 'mesh', 'preset', f'"{a.preset}"')
            t = set_field(t, 'solver', 'phases', '4')
            t = set_field(t, 'output', 'vtk', 'false')
            f = os.path.join(a.out, 'cases', f'{set_name}-{robot}-{k:02}.toml')
            open(f, 'w').write(t)
            files.append(f)
    cmd = [a.helisim, 'sweep', *files, '--jobs', str(a.jobs), '--out', a.out]
    sys.exit(subprocess.run(cmd).returncode)


def conventions():
    """(table, quantity) -> (column, sign) from cases/reference/tables.csv, the one place where the
    reference tables' columns and signs are written down."""
    out = {}
    for r in csv.DictReader(open(os.path.join(ROOT, 'cases', 'reference', 'tables.csv'))):
        out[(r['table'], r['quantity'])] = (r['column'], float(r['sign']))
    return out


def table(a):
    recs = [json.loads(l) for l in open(a.results) if l.strip()]
    conv = conventions()
    refs = {}
    for set_name, t in COMSOL.items():
        for r in csv.DictReader(open(os.path.join(ROOT, 'cases', 'reference', t + '.csv'))):
            refs[(set_name, r['robot'])] = r
    quantities = ['U_star', 'Omega_star', 'Q_star']
    print('| case | reading | U* | Omega* | Q* | U* vs COMSOL | Omega* vs COMSOL | Q* vs COMSOL | U* vs baseline '
          '| tetrahedra | DOFs | s | GB |')
    print('|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|')
    for set_name, robot in CASES:
        name = robot.replace('star', '*')
        ref, t = refs[(set_name, name)], COMSOL[set_name]
        comsol = {}
        for q in quantities:
            if (t, q) in conv:
                column, sign = conv[(t, q)]
                comsol[q] = sign * float(ref[column])
        base = None
        for label, _ in READINGS:
            r = next((x for x in recs if x['set'] == set_name and x['case'] == f'{name} [{label}]'), None)
            if r is None:
                print(f'| {set_name} {name} | {label} | (no result) | | | | | | | | | | |')
                continue
            if base is None:
                base = r['U_star']
            rel = lambda x, c: f'{100 * (x - c) / c:+.1f} %'
            vs = [rel(r[q], comsol[q]) if q in comsol else '-' for q in quantities]
            print(f"| {set_name} {name} | {label} | {r['U_star']:.5e} | {r['Omega_star']:.5f} | {r['Q_star']:.4e} | "
                  f"{' | '.join(vs)} | {rel(r['U_star'], base)} | {r['tets']} | {r['dofs']} | {r['total_seconds']:.0f} | "
                  f"{r['peak_rss_mb'] / 1000:.2f} |")
    # B3 off the axis over B3 on it, per reading and in COMSOL's tables.
    def u(set_name, label):
        r = next((x for x in recs if x['set'] == set_name and x['case'] == f'B3 [{label}]'), None)
        return r['U_star'] if r else None
    column, sign = conv[(COMSOL['channel1-center'], 'U_star')]
    c_on = sign * float(refs[('channel1-center', 'B3')][column])
    column, sign = conv[(COMSOL['channel1-offcenter'], 'U_star')]
    c_off = sign * float(refs[('channel1-offcenter', 'B3')][column])
    print()
    print('| reading | B3 U* off the axis / on it |')
    print('|---|---:|')
    print(f'| COMSOL | {c_off / c_on:.3f} |')
    for label, _ in READINGS:
        on, off = u('channel1-center', label), u('channel1-offcenter', label)
        if on and off:
            print(f'| {label} | {off / on:.3f} |')


ap = argparse.ArgumentParser()
sub = ap.add_subparsers(dest='cmd', required=True)
r = sub.add_parser('run')
r.add_argument('out')
r.add_argument('--preset', default='standard')
r.add_argument('--jobs', type=int, default=2)
r.add_argument('--helisim', default=os.path.join(ROOT, 'target', 'release', 'helisim'))
t = sub.add_parser('table')
t.add_argument('results')
a = ap.parse_args()
run(a) if a.cmd == 'run' else table(a)
