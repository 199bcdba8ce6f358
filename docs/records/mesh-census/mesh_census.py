"""Mesh every case file and print its quality figures against the mesher's targets.

    python3 docs/records/mesh-census/mesh_census.py [--preset P] [--set KEY=VALUE ...] [--phase DEG]
                                           [--every-set] [--channel-length L] [--match TEXT]
                                           [--jobs N] [--helisim PATH] [--out FILE]

Each `cases/channel*/*.toml` is copied to a temporary folder with `[mesh] preset = P` and every
`--set` line under `[mesh]` (e.g. `--set shell = false` for the isotropic mesh), `--phase`
replacing `tail.phase_deg` (of the off-axis set only, unless `--every-set`), and
`--channel-length` replacing `channel.length`. The last two probe geometries the thesis did not
use: they move the tail or the background lattice against each other, which tells whether the
angle targets hold beyond the 55 thesis geometries. Then `helisim mesh COPY -o x.vtu --json` runs
on it, `--jobs` at a time with one thread each. Prints one row per case file, a summary (how many
within 8-165 degrees, the tetrahedra's range and how many above 120k, the area errors' ranges),
and writes the JSON lines to `--out` if given.
"""
import argparse, concurrent.futures, glob, json, os, re, shutil, subprocess, sys, tempfile

ap = argparse.ArgumentParser()
ap.add_argument('--preset', default='standard')
ap.add_argument('--set', action='append', default=[], help='KEY=VALUE under [mesh]')
ap.add_argument('--phase', type=float, help='tail.phase_deg of the off-axis set')
ap.add_argument('--every-set', action='store_true', help='--phase for every set, not the off-axis one only')
ap.add_argument('--channel-length', type=float, help='channel.length of every case file')
ap.add_argument('--match', help='only the case files whose set/name.toml contains this')
ap.add_argument('--jobs', type=int, default=2)
ap.add_argument('--helisim', default='target/release/helisim')
ap.add_argument('--out')
a = ap.parse_args()

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
files = sorted(glob.glob(os.path.join(root, 'cases', 'channel*', '*.toml')))
if a.phase is not None and not a.every_set:
    files = [f for f in files if 'offcenter' in f]
if a.match:
    files = [f for f in files if a.match in os.path.relpath(f, os.path.join(root, 'cases'))]
tmp = tempfile.mkdtemp(prefix='census-')


def one(path):
    text = open(path).read()
    extra = ''.join(f'{kv.split("=", 1)[0].strip()} = {kv.split("=", 1)[1].strip()}\n' for kv in a.set)
    text = re.sub(r'^preset = .*$', f'preset = "{a.preset}"\n' + extra.rstrip('\n'), text, count=1, flags=re.M)
    if a.phase is not None:
        text = re.sub(r'^phase_deg = .*$', f'phase_deg = {a.phase}', text, count=1, flags=re.M)
    if a.channel_length is not None:
        text, n = re.subn(r'^(\[channel\][^\n]*\nradius = [^\n]*\nlength = )[^\n]*$', rf'\g<1>{a.channel_length}', text,
                          count=1, flags=re.M)
        assert n == 1, f'{path}: no [channel] length line'
    name = os.path.basename(os.path.dirname(path)) + '_' + os.path.basename(path)
    copy = os.path.join(tmp, name)
    open(copy, 'w').write(text)
    env = dict(os.environ, RAYON_NUM_THREADS='1')
    p = subprocess.run([a.helisim, 'mesh', copy, '-o', copy + '.vtu', '--json'], capture_output=True, text=True, env=env)
    # The meshes are not kept: 55 standard ones would take about 3 GB.
    for f in [copy + '.vtu', copy + '.boundary.vtu']:
        if os.path.exists(f):
            os.remove(f)
    if p.returncode != 0:
        return name, None, p.stderr.strip().splitlines()[-1] if p.stderr.strip() else f'exit {p.returncode}'
    return name, json.loads(p.stdout), None


with concurrent.futures.ThreadPoolExecutor(a.jobs) as ex:
    results = list(ex.map(one, files))
shutil.rmtree(tmp)
out = open(a.out, 'w') if a.out else None
ok = 0
rows = []
for name, r, err in results:
    if r is None:
        print(f'{name}: FAILED {err}')
        continue
    lo, hi = r['min_dihedral_deg'], r['max_dihedral_deg']
    within = lo >= 8 and hi <= 165
    ok += within
    rows.append(r)
    print(f"{name:32} {r['tets']:7} tets  {lo:6.2f}-{hi:6.2f} deg {'' if within else 'MISS'}  tail {r['tail_area_error']:+.2e}"
          f"  body {r['body_area_error']:+.2e}  volume {r['volume_error']:+.2e}  around {r['tail_edges_around']:.1f}  {r['seconds']:.1f} s")
    if out:
        out.write(json.dumps(dict(r, file=name)) + '\n')
if rows:
    t = [r['tets'] for r in rows]
    rng = lambda k: f"{min(r[k] for r in rows):+.2e}..{max(r[k] for r in rows):+.2e}"
    print(f"{ok} of {len(results)} within 8-165 degrees; dihedral {min(r['min_dihedral_deg'] for r in rows):.2f}-"
          f"{max(r['max_dihedral_deg'] for r in rows):.2f}; tetrahedra {min(t)}-{max(t)}, {sum(x > 120000 for x in t)} above 120k;"
          f" tail area {rng('tail_area_error')}; body area {rng('body_area_error')}; volume {rng('volume_error')};"
          f" edges around {min(r['tail_edges_around'] for r in rows):.1f}-{max(r['tail_edges_around'] for r in rows):.1f};"
          f" mesh time {min(r['seconds'] for r in rows):.1f}-{max(r['seconds'] for r in rows):.1f} s (one thread)")
sys.exit(0 if ok == len(results) else 1)
