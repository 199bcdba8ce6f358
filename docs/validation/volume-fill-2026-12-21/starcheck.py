"""Pressure vertices of a P2 mesh whose star has no free velocity node, and elements with all ten nodes
on Dirichlet boundaries (wall 1, body 4, tail 5; inlet 2 and outlet 3 are natural).

usage: python3 starcheck.py MESH.msh   (helisim mesh CASE -o x.vtu --msh MESH.msh)
"""
import sys

import meshio
import numpy as np

m = meshio.read(sys.argv[1])
tets = np.vstack([c.data for c in m.cells if c.type == "tetra10"])
tri = [ (c.data, t[0]) for c, t in zip(m.cells, m.cell_data["gmsh:physical"]) if c.type.startswith("triangle")]
bnode = np.zeros(len(m.points), bool)
marker = np.zeros(len(m.points), int)
for d, tag in tri:
    bnode[d.ravel()] = True
    marker[d.ravel()] = np.maximum(marker[d.ravel()], tag)
# Dirichlet: wall 1, body 4, tail 5 (inlet 2 / outlet 3 are natural)
dir_node = np.isin(marker, [1, 4, 5]) & bnode
verts = np.unique(tets[:, :4])
free_in_star = np.zeros(len(m.points), bool)
for t in tets:
    if not dir_node[t].all():
        free_in_star[t[:4]] = True
bad = [v for v in verts if not free_in_star[v]]
print(sys.argv[1], len(tets), "tets; pressure vertices with no free velocity in their star:", len(bad))
for v in bad[:10]:
    print("  ", v, m.points[v], "marker", marker[v])
# tets with all 10 nodes Dirichlet
alld = dir_node[tets].all(axis=1)
print("  tets with all 10 nodes Dirichlet:", alld.sum())
