"""Off-centre ALE runs against the quasi-steady travelling-wave sweep, COMSOL and each other.

    python3 docs/records/ale/offcenter_table.py docs/records/ale/runs/channel1-offcenter-*-result.json

The runs are the thesis' deforming mesh ("deforming") or the rotating mesh with its wall map
("rotating"), both with the thesis' tail model; where a robot has both at the same steps per
revolution, "vs other mesh" is the difference of this run's U* (Omega*) from the other's.

Each argument is a `helisim ale` result.json: U*, Omega*, Q* averaged over the last revolution, min and
max in `last_revolution`. The quasi-steady reference is the 4-phase travelling-wave record of the
same robot (docs/validation/channel1-offcenter-coarse-wave.jsonl, same tail model, coarse preset),
COMSOL's table cases/reference/comsol_channel1_offcenter.csv (its Q column X1; Omega not given).
Q* is printed from nose to tail, COMSOL's sign.
"""
import csv
import json
import os
import sys

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def pct(a, b):
    return f"{100 * (a - b) / b:+.1f} %"


def main():
    qs = {}
    for line in open(os.path.join(ROOT, "docs/validation/channel1-offcenter-coarse-wave.jsonl")):
        if line.strip():
            r = json.loads(line)
            qs[r["case"]] = r
    com = {r["robot"]: r for r in csv.DictReader(open(os.path.join(ROOT, "cases/reference/comsol_channel1_offcenter.csv")))}
    runs = sorted((json.load(open(p)) for p in sys.argv[1:]), key=lambda r: r["case"])
    print("| robot | U* ALE avg [min, max] | vs q.-s. | COMSOL U* avg [min, max] | vs COMSOL | Omega* ALE | vs q.-s. "
          "| Q* ALE | vs q.-s. | COMSOL X1 | vs COMSOL | mesh | steps/rev | vs other mesh U* (Omega*) "
          "| min deformed dihedral | s/step | wall | peak RSS |")
    print("|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|")
    motion = lambda r: "rotating" if "rotating" in r["model"] else "deforming"
    runs.sort(key=lambda r: (r["case"], r["steps_per_revolution"], motion(r)))
    for r in runs:
        # Older records spell the keys in lower case.
        lr = {k.lower(): v for k, v in r["last_revolution"].items()}
        q, c = qs[r["case"]], com[r["case"]]
        u, w, qq = r["U_star"], r["Omega_star"], -r["Q_star"]
        cu = float(c["U_avg"])
        other = [o for o in runs if o["case"] == r["case"] and motion(o) != motion(r)
                 and o["steps_per_revolution"] == r["steps_per_revolution"]]
        vs = (f"{pct(u, other[0]['U_star'])} ({pct(w, other[0]['Omega_star'])})" if other else "")
        print(f"| {r['case']} | {u:.4e} [{lr['u_star']['min']:.3e}, {lr['u_star']['max']:.3e}] | {pct(u, q['U_star'])} "
              f"| {cu:.2e} [{float(c['U_min']):.2e}, {float(c['U_max']):.2e}] | {pct(u, cu)} "
              f"| {w:.4f} | {pct(w, q['Omega_star'])} | {qq:.3e} | {pct(qq, -q['Q_star'])} "
              f"| {float(c['X1_avg']):.2e} | {pct(qq, float(c['X1_avg']))} | {motion(r)} | {r['steps_per_revolution']} | {vs} "
              f"| {r['deformed_min_dihedral_deg']:.1f} deg "
              f"| {r['seconds_per_step_mean']:.1f} | {r['total_seconds']:.0f} s | {r['peak_rss_mb'] / 1024:.1f} GB |")


if __name__ == "__main__":
    main()
