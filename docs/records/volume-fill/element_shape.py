"""Per-tetrahedron volume over the cube of its mean edge, relative to a regular tetrahedron's.

    python3 docs/records/volume-fill/element_shape.py MESH.vtu

1 for a regular tetrahedron, 0.707 for a Kuhn tetrahedron (edges a, a, a, a sqrt 2, a sqrt 2,
a sqrt 3; volume a^3 / 6). The mean over a mesh is how many elements a mesh of regular tetrahedra
with the same edges would need, as a fraction of this one's. Read with meshio (vertices only).
"""
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
cells = np.concatenate([c.data for c in m.cells if c.type.startswith('tetra')])[:, :4].astype(np.int64)
p = m.points[cells]
e = [p[:, j] - p[:, i] for i, j in [(0,1),(0,2),(0,3),(1,2),(1,3),(2,3)]]
L = np.stack([np.linalg.norm(x, axis=1) for x in e], axis=1)
vol = np.abs(np.einsum('ij,ij->i', e[0], np.cross(e[1], e[2]))) / 6
eff = vol / L.mean(axis=1)**3 / (1 / (6 * np.sqrt(2)))
x = p.mean(axis=1)[:, 0]
print(f"{len(cells)} tets; volume/(mean edge)^3 over a regular tetrahedron's: mean {eff.mean():.3f}, median {np.median(eff):.3f}; "
      f"elements a mesh of regular tetrahedra of the same mean edges would need, over these: {np.mean(eff):.3f}")
for lo, hi in [(-60, -10), (-10, 6), (6, 60)]:
    k = (x >= lo) & (x < hi)
    print(f"  centroids at {lo} <= x < {hi}: {k.sum()} tets, mean {eff[k].mean():.3f}")
