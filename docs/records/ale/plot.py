"""Time series of ALE runs (series.csv) as PNG: U*, Omega*, Q* against t, and the deformed mesh's
smallest dihedral angle (and the columns of `ale_mesh_quality` histories).

    python3 docs/records/ale/plot.py OUT.png LABEL=path/series.csv [LABEL=path/series.csv ...]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    out = sys.argv[1]
    runs = [a.split("=", 1) for a in sys.argv[2:]]
    keys = [("U_star", "U*"), ("Omega_star", "Omega* (rad per period)"), ("Q_star", "Q* (towards the nose)"),
            ("min_dihedral_deg", "min dihedral (deg)"), ("min_jacobian", "min curved Jacobian ratio"),
            ("inverted", "inverted elements")]
    present = set()
    for _, path in runs:
        present.update(csv.DictReader(open(path)).fieldnames)
    keys = [k for k in keys if k[0] in present]
    fig, axes = plt.subplots(len(keys), 1, figsize=(7, 2.2 * len(keys) + 0.5), sharex=True, squeeze=False)
    axes = axes[:, 0]
    for label, path in runs:
        rows = list(csv.DictReader(open(path)))
        t = [float(r["t"]) for r in rows]
        for ax, (k, name) in zip(axes, keys):
            if k in rows[0]:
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
