"""Time series of ALE runs (series.csv) as PNG: U*, Omega*, Q* against t, and the deformed mesh's
smallest dihedral angle.

    python3 docs/ale/plot.py OUT.png LABEL=path/series.csv [LABEL=path/series.csv ...]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    out = sys.argv[1]
    runs = [a.split("=", 1) for a in sys.argv[2:]]
    fig, axes = plt.subplots(4, 1, figsize=(7, 9), sharex=True)
    keys = [("U_star", "U*"), ("Omega_star", "Omega* (rad per period)"), ("Q_star", "Q* (towards the nose)"),
            ("min_dihedral_deg", "min dihedral (deg)")]
    for label, path in runs:
        rows = list(csv.DictReader(open(path)))
        t = [float(r["t"]) for r in rows]
        for ax, (k, name) in zip(axes, keys):
            ax.plot(t, [float(r[k]) for r in rows], marker="o", ms=3, label=label)
            ax.set_ylabel(name)
    axes[-1].set_xlabel("t (tail revolutions)")
    axes[0].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
