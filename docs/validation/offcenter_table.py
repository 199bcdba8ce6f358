"""Off-centre table: helisim's phase min / max / average against COMSOL's.

    python3 docs/validation/offcenter_table.py sweep/results.jsonl cases/reference/comsol_channel1_offcenter.csv
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from table import load  # noqa: E402

rows, com = load(sys.argv[1], sys.argv[2])
# COMSOL's off-centre table has U* and two columns X1, X2 whose labels are lost (both printed as "Q").
print("| robot | phases | U* avg (min-max) helisim | U* avg (min-max) COMSOL | U diff | Omega* avg (min-max) helisim "
      "| -Q* avg (min-max) helisim | X1 avg (min-max) COMSOL | X2 avg COMSOL | Q diff vs X1 | wall time |")
print("|---|---:|---|---|---:|---|---|---|---:|---:|---:|")
for r in rows:
    c = com.get(r["case"])
    if c is None:
        continue
    u, w, q = r["U_star"], r["Omega_star"], -r["Q_star"]
    cu, cq, cx2 = float(c["U_avg"]), float(c["X1_avg"]), float(c["X2_avg"])
    print(f"| {r['case']} | {r['phases']} | {u:.4e} ({r['U_star_min']:.4e}-{r['U_star_max']:.4e}) "
          f"| {cu:.4e} ({float(c['U_min']):.4e}-{float(c['U_max']):.4e}) | {100*(u-cu)/cu:+.1f} % "
          f"| {w:.4f} ({r['Omega_star_min']:.4f}-{r['Omega_star_max']:.4f}) "
          f"| {q:.3e} ({-r['Q_star_max']:.3e}-{-r['Q_star_min']:.3e}) "
          f"| {cq:.3e} ({float(c['X1_min']):.3e}-{float(c['X1_max']):.3e}) | {cx2:.3e} | {100*(q-cq)/cq:+.1f} % "
          f"| {r['total_seconds']:.0f} s |")
