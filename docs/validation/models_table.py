"""Both tail models side by side against COMSOL: rigid helix and the thesis' travelling wave.

    python3 docs/validation/models_table.py RIGID.jsonl WAVE.jsonl cases/reference/comsol_<set>.csv

Off-centre records give phase averages (COMSOL's off-centre table has no Omega: its column is left blank).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from table import load  # noqa: E402


def pct(a, b):
    return f"{100 * (a - b) / b:+.1f} %"


rigid, com = load(sys.argv[1], sys.argv[3])
wave, _ = load(sys.argv[2], sys.argv[3])
by_case = {r["case"]: r for r in rigid}
print("| robot | U* rigid | U* wave | U* COMSOL | wave vs COMSOL | Omega* rigid | Omega* wave | Omega* COMSOL "
      "| wave vs COMSOL | Q* rigid | Q* wave | Q* COMSOL | wave vs COMSOL | wave tets | wave time |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for w in wave:
    c, r = com.get(w["case"]), by_case.get(w["case"])
    if c is None or r is None:
        continue
    cu = float(c["U_avg"])
    cw = float(c["W_avg"]) if c.get("W_avg") not in (None, "") else None
    cq = float(c["Q_avg"]) if c.get("Q_avg") not in (None, "") else float(c["X1_avg"])
    ow = f"{cw:.4f} | {pct(w['Omega_star'], cw)}" if cw else " | "
    print(f"| {w['case']} | {r['U_star']:.4e} | {w['U_star']:.4e} | {cu:.4e} | {pct(w['U_star'], cu)} "
          f"| {r['Omega_star']:.4f} | {w['Omega_star']:.4f} | {ow} "
          f"| {-r['Q_star']:.3e} | {-w['Q_star']:.3e} | {cq:.3e} | {pct(-w['Q_star'], cq)} "
          f"| {w['tets']} | {w['total_seconds']:.0f} s |")
