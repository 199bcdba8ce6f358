"""ALE results against the quasi-steady mobility of the same tail model and COMSOL.

    python3 docs/records/ale/table.py docs/records/ale/channel1-center.jsonl cases/reference/comsol_channel1_center.csv

Each record is a `helisim ale --quasi-steady` result.json: U*, Omega*, Q* averaged over the last
revolution (min and max in `last_revolution`), the quasi-steady values on the initial mesh.
Q* is printed from nose to tail, COMSOL's sign (docs/reference/outputs.md, conventions).
"""
import csv
import json
import sys


def pct(a, b):
    if a is None or b is None or b != b:
        return "n/a"
    return f"{100 * (a - b) / b:+.1f} %"


def main():
    rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
    com = {}
    for r in csv.DictReader(open(sys.argv[2])):
        com.setdefault(r["robot"], r)
    print("| robot | U* ALE | vs quasi-steady | U* COMSOL | vs COMSOL | Omega* ALE | vs q.-s. | Omega* COMSOL | vs COMSOL "
          "| Q* ALE | vs q.-s. | Q* COMSOL | vs COMSOL | tets | DOFs | steps | s/step | wall | peak RSS |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        c = com.get(r["case"])
        qs = r.get("quasi_steady") or {}
        u, w, q = r["U_star"], r["Omega_star"], -r["Q_star"]
        qu, qw = qs.get("U_star"), qs.get("Omega_star")
        qq = -qs["Q_star"] if "Q_star" in qs else None
        cu, cw, cq = (float(c["U_avg"]), float(c["W_avg"]), float(c["Q_avg"])) if c else (float("nan"),) * 3
        print(f"| {r['case']} | {u:.4e} | {pct(u, qu)} | {cu:.4e} | {pct(u, cu)} | {w:.4f} | {pct(w, qw)} | {cw:.4f} | {pct(w, cw)} "
              f"| {q:.3e} | {pct(q, qq)} | {cq:.3e} | {pct(q, cq)} | {r['tets']} | {r['dofs']} | {r['steps']} "
              f"| {r['seconds_per_step_mean']:.1f} | {r['total_seconds']:.0f} s | {r['peak_rss_mb'] / 1024:.1f} GB |")


if __name__ == "__main__":
    main()
