"""Compare the isotropic swimmer mesh with the experimental tail shell (independent reader: meshio + matplotlib).

    helisim mesh cases/channel1-center/B3.toml -o /tmp/iso.vtu
    helisim mesh B3-with-shell_ratio-3.toml -o /tmp/shell.vtu
    python3 docs/methods/meshing/render_shell.py /tmp/iso /tmp/shell docs/methods/meshing

writes shell.png: the elements cut by a plane across the tail (x = X_CUT) and by a plane along it (z = Z_CUT):
the section polygons of the straight elements, for both meshes, with each mesh's tetrahedron count.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import meshio  # noqa: E402
import numpy as np  # noqa: E402

X_CUT = -2.4137  # across the tail (off the grid planes)
Z_CUT = 0.0137  # along it
EDGES = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]


def cut(points, tets, axis, value, window):
    """The section polygons (on the other two axes) of the tetrahedra crossing the plane x[axis] = value, in window."""
    x = points[tets]
    d = x[:, :, axis] - value
    crossing = (d.min(axis=1) < 0) & (d.max(axis=1) > 0)
    others = [k for k in range(3) if k != axis]
    c = x.mean(axis=1)
    (a0, a1), (b0, b1) = window
    inside = (c[:, others[0]] > a0) & (c[:, others[0]] < a1) & (c[:, others[1]] > b0) & (c[:, others[1]] < b1)
    polygons = []
    for t, dt in zip(x[crossing & inside], d[crossing & inside]):
        pts = []
        for i, j in EDGES:
            if dt[i] * dt[j] < 0:
                f = dt[i] / (dt[i] - dt[j])
                pts.append((t[i] + f * (t[j] - t[i]))[others])
        pts = np.array(pts)
        centre = pts.mean(axis=0)
        order = np.argsort(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))
        polygons.append(np.vstack([pts[order], pts[order][:1]]))
    return polygons


iso_stem, shell_stem, out = sys.argv[1], sys.argv[2], sys.argv[3]
fig, axes = plt.subplots(2, 2, figsize=(12, 9), dpi=150, gridspec_kw={"height_ratios": [1, 0.7]})
for col, (stem, name) in enumerate([(iso_stem, "isotropic (default)"), (shell_stem, "with the tail shell (ratio 3)")]):
    m = meshio.read(stem + ".vtu")
    tets = m.cells_dict["tetra10"][:, :4].astype(np.int64)
    p = m.points
    segs = cut(p, tets, 0, X_CUT, ((-0.6, 0.6), (-0.6, 0.6)))
    ax = axes[0, col]
    for s in segs:
        ax.plot(s[:, 0], s[:, 1], color="k", lw=0.3)
    ax.set_aspect("equal")
    ax.set_xlim(-0.45, 0.05)
    ax.set_ylim(-0.25, 0.25)
    ax.set_xlabel("y")
    ax.set_ylabel("z")
    ax.set_title(f"{name}: {len(tets)} tetrahedra\nsection x = {X_CUT}")
    segs = cut(p, tets, 2, Z_CUT, ((-2.9, -1.9), (-0.6, 0.3)))
    ax = axes[1, col]
    for s in segs:
        ax.plot(s[:, 0], s[:, 1], color="k", lw=0.3)
    ax.set_aspect("equal")
    ax.set_xlim(-2.8, -2.0)
    ax.set_ylim(-0.45, 0.05)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(f"section z = {Z_CUT}")
fig.tight_layout()
fig.savefig(out + "/shell.png", bbox_inches="tight")
print("wrote", out + "/shell.png")
