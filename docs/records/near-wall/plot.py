"""U* and Omega* of B3 (channel 1) and B3* (channel 2) against the offset, with the thesis' COMSOL
values (on the axis; channel 1's U* also 0.4 off it) and the experiments (mean and one standard
deviation, position in the channel unknown), as near-wall.png.

    python3 docs/records/near-wall/plot.py docs/records/near-wall
"""
import csv, math, os, sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

d = sys.argv[1]
ref = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(d)))), 'cases', 'reference')
if not os.path.isdir(ref):
    ref = os.path.join(os.getcwd(), 'cases', 'reference')


def table(name, robot):
    for r in csv.DictReader(open(os.path.join(ref, name))):
        if r['robot'] == robot:
            return r
    raise SystemExit(f'{robot} not in {name}')


D = 0.01
sets = [('B3', 'B3', 'channel 1', 1.8, [('comsol_channel1_center.csv', 0.0), ('comsol_channel1_offcenter.csv', 0.4)],
         'experiments_channel1.csv'),
        ('B3star', 'B3*', 'channel 2', 1.2, [('comsol_channel2_center.csv', 0.0)], 'experiments_channel2.csv')]
fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
for col, (file, robot, channel, radius, comsol, exp) in enumerate(sets):
    rows = sorted(csv.DictReader(open(os.path.join(d, f'{file}.csv'))), key=lambda r: float(r['placement.offset']))
    off = [float(r['placement.offset']) for r in rows]
    e = table(exp, robot)
    f = float(e['f_hz'])
    for row, (key, label, col_c, exp_v, exp_s) in enumerate([
            ('U', 'U*', 'U_avg', float(e['U_m_s']) / (f * D), float(e['U_std_m_s']) / (f * D)),
            ('Omega', 'Omega* (rad per tail period)', 'W_avg', 2 * math.pi * float(e['Omega_hz']) / f,
             2 * math.pi * float(e['Omega_std_hz']) / f)]):
        ax = axes[row][col]
        y = [float(r[f'{key}_star']) for r in rows]
        lo = [float(r[f'{key}_star_min']) for r in rows]
        hi = [float(r[f'{key}_star_max']) for r in rows]
        ax.fill_between(off, lo, hi, color='tab:blue', alpha=0.2, label='helisim, range over the tail phases')
        ax.plot(off, y, 'o-', color='tab:blue', label='helisim, phase average (coarse)')
        for name, o in comsol:
            r = table(name, robot)
            if col_c in r:  # the off-centre table's other columns lost their labels: U* only
                ax.plot([o], [float(r[col_c])], 's', color='tab:red', ms=8,
                        label='thesis COMSOL' if o == comsol[0][1] else None)
        ax.axhspan(exp_v - exp_s, exp_v + exp_s, color='tab:green', alpha=0.15)
        ax.axhline(exp_v, color='tab:green', label='experiment (position unknown)')
        ax.axvline(radius - 0.79, color='grey', ls=':', lw=1)
        ax.set_xlabel(f'offset from the channel axis (the body touches the wall at {radius - 0.79:.2f})')
        ax.set_ylabel(label)
        ax.set_title(f'{robot} in {channel}')
        ax.grid(alpha=0.3)
        if row == 0 and col == 0:
            ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(d, 'near-wall.png'), dpi=110)
