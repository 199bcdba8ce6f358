"""Three-preset mesh convergence of U*, Omega*, Q* with Richardson extrapolation.

    python3 docs/records/convergence/preset_convergence.py OUT.jsonl [--helisim PATH] [--set KEY=VALUE ...]
                                                  [--level-set PRESET:KEY=VALUE ...] [--report-only]
                                                  [--case 'LABEL=SET/NAME.toml' ...]

Runs `helisim run CASE --preset P --out DIR` for B3 and D3 on the channel axis and B3 0.4 off it
(tail phase 0, `--phases 1`) at the coarse, standard and fine presets, one after the other, appends
each result.json to OUT.jsonl (a run already in it is not repeated: the study can be interrupted and
resumed), and prints per case the observed order (nan where the sequence is not monotone with
shrinking steps, so that no order can be observed) `p = ln((f_c - f_s) / (f_s - f_f)) / ln 1.5`, the
extrapolated `f_inf = f_f - (f_s - f_f) / (1.5^p - 1)` and each preset's distance from it. `--set`
lines go under `[mesh]` of a copy of the case file (e.g. `--set shell=false` for the isotropic mesh);
`--level-set` lines only at one preset's level (e.g. `--level-set coarse:shell_layers=2`, the study of
docs/validation.md whose coarse level takes the standard preset's two shell layers). `--case` replaces the
three cases (on the axis, all phases' average; e.g. `--case 'D6 centre=channel1-experiment/D6.toml'`).
"""
import argparse, json, math, os, re, shutil, subprocess, tempfile

ap = argparse.ArgumentParser()
ap.add_argument('out')
ap.add_argument('--helisim', default='target/release/helisim')
ap.add_argument('--set', action='append', default=[])
ap.add_argument('--level-set', action='append', default=[], help='PRESET:KEY=VALUE, at that level only')
ap.add_argument('--report-only', action='store_true')
ap.add_argument('--case', action='append', default=[], help="'LABEL=SET/NAME.toml' instead of the three cases")
a = ap.parse_args()
root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
cases = [('B3 centre', 'channel1-center/B3.toml', []), ('D3 centre', 'channel1-center/D3.toml', []),
         ('B3 off-centre, phase 0', 'channel1-offcenter/B3.toml', ['--phases', '1'])]
if a.case:
    cases = [(kv.split('=', 1)[0], kv.split('=', 1)[1], []) for kv in a.case]
presets = ['coarse', 'standard', 'fine']

done = {}
if os.path.exists(a.out):
    for line in open(a.out):
        r = json.loads(line)
        done[(r['study_label'], r['study_preset'])] = r
tmp = tempfile.mkdtemp(prefix='convergence-')
for label, path, extra in cases:
    for p in presets:
        if (label, p) in done or a.report_only:
            continue
        text = open(os.path.join(root, 'cases', path)).read()
        sets = a.set + [kv.split(':', 1)[1] for kv in a.level_set if kv.split(':', 1)[0] == p]
        lines = ''.join(f'{kv.split("=", 1)[0].strip()} = {kv.split("=", 1)[1].strip()}\n' for kv in sets)
        text = re.sub(r'^\[mesh\][^\n]*\n', '[mesh]\n' + lines, text, count=1, flags=re.M)
        copy = os.path.join(tmp, os.path.basename(path))
        open(copy, 'w').write(text)
        outdir = os.path.join(tmp, f'{label[:2]}-{p}')
        cmd = ['/usr/bin/time', '-f', '%e %M', a.helisim, 'run', copy, '--preset', p, '--out', outdir] + extra
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise SystemExit(f'{label} {p}: {proc.stderr[-2000:]}')
        wall, kb = proc.stderr.strip().splitlines()[-1].split()
        r = json.load(open(os.path.join(outdir, 'result.json')))
        shutil.rmtree(outdir)  # the VTK output of a fine mesh is a few hundred MB
        r.update(study_label=label, study_preset=p, study_wall_s=float(wall), study_peak_gb=int(kb) / 1e6,
                 study_mesh_settings=sets)
        with open(a.out, 'a') as f:
            f.write(json.dumps(r) + '\n')
        done[(label, p)] = r
        print(f'{label} {p}: {r.get("tets")} tets, U* {r["U_star"]:.6e}, {wall} s, {int(kb) / 1e6:.2f} GB', flush=True)

print('| case | level | tets | DOFs | U* | Omega* | Q* | wall | peak RSS |')
print('|---|---|---:|---:|---:|---:|---:|---:|---:|')
dist = []
for label, _, _ in cases:
    rows = [done.get((label, p)) for p in presets]
    if any(r is None for r in rows):
        continue
    for p, r in zip(presets, rows):
        print(f"| {label} | {p} | {r.get('tets')} | {r.get('dofs')} | {r['U_star']:.5e} | {r['Omega_star']:.6f} | "
              f"{r['Q_star']:.5e} | {r['study_wall_s']:.1f} s | {r['study_peak_gb']:.2f} GB |")
    ext = []
    for k in ['U_star', 'Omega_star', 'Q_star']:
        c, s, f = (r[k] for r in rows)
        # Only a monotone sequence with shrinking steps has an asymptotic order (`richardson.rs`).
        if (c - s) * (s - f) <= 0 or abs(c - s) <= abs(s - f):
            ext.append((float('nan'), float('nan')))
            continue
        order = math.log((c - s) / (s - f)) / math.log(1.5)
        ext.append((f - (s - f) / (1.5 ** order - 1), order))
    print(f"| {label} | extrapolated (order) | | | {ext[0][0]:.5e} ({ext[0][1]:.2f}) | {ext[1][0]:.6f} ({ext[1][1]:.2f}) | "
          f"{ext[2][0]:.5e} ({ext[2][1]:.2f}) | | |")
    dist.append((label, [[(r[k] / e[0] - 1) * 100 for k, e in zip(['U_star', 'Omega_star', 'Q_star'], ext)] for r in rows]))
print()
print('| case | U* / Omega* / Q* from the extrapolated values | coarse | standard | fine |')
print('|---|---|---:|---:|---:|')
for label, d in dist:
    print(f"| {label} | | " + ' | '.join(' / '.join(f'{x:+.2f}' for x in lvl) + ' %' for lvl in d) + ' |')
