"""Side-by-side markdown table of helisim records against a COMSOL table (DESIGN.md section 2 units).

    python3 docs/validation/table.py docs/validation/channel1-center-coarse.jsonl cases/reference/comsol_channel1_center.csv
"""
import csv
import json
import sys


def load(records, comsol):
    """helisim's JSON-lines records, and COMSOL's rows by robot (the first row of a robot)."""
    rows = [json.loads(line) for line in open(records) if line.strip()]
    com = {}
    for r in csv.DictReader(open(comsol)):
        com.setdefault(r["robot"], r)
    return rows, com


def main():
    rows, com = load(sys.argv[1], sys.argv[2])
    print("| robot | U* helisim | U* COMSOL | diff | Omega* helisim | Omega* COMSOL | diff | Q* helisim (nose to tail) "
          "| Q* COMSOL | diff | tets | DOFs | wall time | peak RSS |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        c = com.get(r["case"])
        if c is None:
            continue
        u, w, q = r["U_star"], r["Omega_star"], -r["Q_star"]
        cu, cw, cq = float(c["U_avg"]), float(c["W_avg"]), float(c["Q_avg"])
        print(f"| {r['case']} | {u:.4e} | {cu:.4e} | {100*(u-cu)/cu:+.1f} % | {w:.4f} | {cw:.4f} | {100*(w-cw)/cw:+.1f} % "
              f"| {q:.3e} | {cq:.3e} | {100*(q-cq)/cq:+.1f} % | {r['tets']} | {r['dofs']} | {r['total_seconds']:.0f} s "
              f"| {r['peak_rss_mb']/1024:.1f} GB |")


if __name__ == "__main__":
    main()
