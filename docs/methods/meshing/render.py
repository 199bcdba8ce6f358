"""Render pictures of a helisim swimmer mesh (independent reader: meshio + matplotlib).

    helisim mesh cases/channel1-center/B3.toml -o /tmp/b3.vtu
    python3 docs/methods/meshing/render.py /tmp/b3 docs/methods/meshing

reads /tmp/b3.vtu and /tmp/b3.boundary.vtu, writes tail.png (the tail and the body's rear, surface
triangles coloured by marker), slice.png (the elements cut by the plane z = 0.0137 near the swimmer) and
dihedral.png (the histogram of all dihedral angles, computed here from the .vtu's vertices, independently of
helisim's own report).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import meshio  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

stem, out = sys.argv[1], sys.argv[2]
b = meshio.read(stem + ".boundary.vtu")
tri = b.cells_dict["triangle6"][:, :3].astype(np.int64)
marker = b.cell_data_dict["marker"]["triangle6"].ravel().astype(int)
p = b.points

# Tail and rear of the body, x in [-2.5, 0.8].
sel = (marker >= 4) & (p[tri].mean(axis=1)[:, 0] > -2.5) & (p[tri].mean(axis=1)[:, 0] < 0.8)
colours = {4: (0.75, 0.75, 0.8), 5: (0.95, 0.6, 0.3)}
fig = plt.figure(figsize=(10, 5), dpi=150)
ax = fig.add_subplot(projection="3d")
polys = p[tri[sel]]
pc = Poly3DCollection(polys, facecolors=[colours[m] for m in marker[sel]], edgecolors="k", linewidths=0.15)
ax.add_collection3d(pc)
ax.set_xlim(-2.5, 0.8)
ax.set_ylim(-0.9, 0.9)
ax.set_zlim(-0.9, 0.9)
ax.set_box_aspect((3.3, 1.8, 1.8))
ax.view_init(elev=20, azim=-60)
ax.set_axis_off()
ax.set_title("tail (orange) and body rear (grey): boundary triangles of the curved P2 mesh")
fig.savefig(out + "/tail.png", bbox_inches="tight")

# Elements cut by z = 0.0137, drawn as their vertex triangles projected on the plane.
v = meshio.read(stem + ".vtu")
tets = v.cells_dict["tetra10"][:, :4].astype(np.int64)
q = v.points
# Just off the grid plane z = 0, so that the cut is a proper section.
z = q[tets][:, :, 2] - 0.0137
cut = (z.min(axis=1) < 0) & (z.max(axis=1) > 0)
c = q[tets].mean(axis=1)
cut &= (c[:, 0] > -6) & (c[:, 0] < 5.5)
fig, ax = plt.subplots(figsize=(12, 4.5), dpi=150)
for t in tets[cut]:
    xy = q[t][:, :2]
    for i in range(4):
        for j in range(i + 1, 4):
            ax.plot(xy[[i, j], 0], xy[[i, j], 1], color="k", lw=0.1)
ax.set_aspect("equal")
ax.set_xlabel("x")
ax.set_ylabel("y")
ax.set_title("elements cut by the plane z = 0.0137 (edges projected): graded from the tail to the wall")
fig.savefig(out + "/slice.png", bbox_inches="tight")

# Dihedral angles of every tetrahedron (straight, from its four vertices), independent of helisim's report.
x = q[tets]
faces = [(1, 2, 3), (0, 2, 3), (0, 1, 3), (0, 1, 2)]  # face i is opposite vertex i
normals = []
for i, (a, b, cc) in enumerate(faces):
    n = np.cross(x[:, b] - x[:, a], x[:, cc] - x[:, a])
    # Outward: away from the opposite vertex.
    s_ = np.sign(np.einsum("ij,ij->i", n, x[:, i] - x[:, a]))
    normals.append(-n * s_[:, None])
angles = []
for i in range(4):
    for j in range(i + 1, 4):
        # The edge shared by faces i and j; the dihedral angle is pi minus the angle between the outward normals.
        ni, nj = normals[i], normals[j]
        cosang = np.einsum("ij,ij->i", ni, nj) / (np.linalg.norm(ni, axis=1) * np.linalg.norm(nj, axis=1))
        angles.append(180.0 - np.degrees(np.arccos(np.clip(cosang, -1.0, 1.0))))
angles = np.concatenate(angles)
fig, ax = plt.subplots(figsize=(8, 3.5), dpi=150)
ax.hist(angles, bins=np.arange(0, 181, 2.5), color="0.4")
ax.set_yscale("log")
for bound in (8, 165):
    ax.axvline(bound, color="r", lw=0.8)
ax.set_xlabel("dihedral angle (degrees)")
ax.set_ylabel("count")
ax.set_title(f"{len(tets)} tetrahedra: dihedral angles {angles.min():.2f}..{angles.max():.2f} (target 8..165, red)")
fig.savefig(out + "/dihedral.png", bbox_inches="tight")
print(f"dihedral range {angles.min():.2f}..{angles.max():.2f} over {len(tets)} tetrahedra")
print("wrote", out + "/tail.png", out + "/slice.png", out + "/dihedral.png")
