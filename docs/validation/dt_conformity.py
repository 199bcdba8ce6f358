"""Which boundary triangles of a tetrahedral mesh are faces of the Delaunay tetrahedralisation
of its vertices: the part of a boundary that a Delaunay fill would have to recover.

usage: python3 dt_conformity.py MESH.msh

Reads the mesh (meshio), takes the corner nodes of its boundary triangles (the MSH physical
groups) and asks scipy's Qhull for the Delaunay tetrahedralisation of (a) the boundary vertices
alone and (b) every vertex of the mesh. Prints, per physical group, how many of its triangles
are not faces of it. Qhull triangulates cospherical sets arbitrarily ('Qt'), so on a lattice
(the channel wall's rows of vertices) a missing triangle may be a tie, not a conflict; the\njoggled run ('QJ') tells them apart.
"""
import sys
import time

import meshio
import numpy as np
from scipy.spatial import Delaunay


def as_rows(a):
    a = np.ascontiguousarray(np.sort(a, axis=1))
    return a.view([("", a.dtype)] * a.shape[1]).ravel()


def dt_faces(points, index, options=None):
    t0 = time.time()
    d = Delaunay(points[index], qhull_options=options)
    s = index[d.simplices]
    faces = np.vstack([s[:, [0, 1, 2]], s[:, [0, 1, 3]], s[:, [0, 2, 3]], s[:, [1, 2, 3]]])
    return as_rows(faces), len(d.simplices), time.time() - t0


def main(path):
    m = meshio.read(path)
    # helisim's markers, for files that carry no physical names (gmsh's own output)
    names = {1: "wall", 2: "inlet", 3: "outlet", 4: "body", 5: "tail"}
    names.update({int(v[0]): k for k, v in m.field_data.items() if int(v[1]) == 2})
    groups = []
    for block, tags in zip(m.cells, m.cell_data["gmsh:physical"]):
        if block.type.startswith("triangle"):
            groups.append((names.get(int(tags[0]), str(tags[0])), block.data[:, :3]))
    tets = np.vstack([c.data[:, :4] for c in m.cells if c.type.startswith("tetra")])
    boundary = np.unique(np.vstack([g for _, g in groups]))
    corners = np.unique(tets)
    print(f"{path}: {len(tets)} tetrahedra, {sum(len(g) for _, g in groups)} boundary triangles, "
          f"{len(boundary)} boundary vertices, {len(corners)} vertices")
    runs = [("the boundary vertices", boundary, None), ("every vertex", corners, None)]
    # Qhull's joggle ('QJ') perturbs the points by about 1e-11 of their extent: ties on a lattice
    # then resolve one way or the other, conflicts stay.
    runs.append(("the boundary vertices, joggled (QJ)", boundary, "QJ"))
    for label, index, options in runs:
        faces, n, dt = dt_faces(m.points, index, options)
        cells = []
        for name, g in groups:
            missing = (~np.isin(as_rows(g), faces)).sum()
            cells.append(f"{name} {missing}/{len(g)} ({100.0 * missing / len(g):.1f} %)")
        print(f"  Delaunay of {label}: {n} tetrahedra, {dt:.1f} s; not faces of it: " + ", ".join(cells))


if __name__ == "__main__":
    main(sys.argv[1])
