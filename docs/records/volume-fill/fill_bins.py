"""Where a fill's tetrahedra are: binned by the distance of each centroid from the nearest
vertex of the tail (the offset tube, marker 5), the body (4) or the wall (1), whichever is nearest.

    python3 docs/records/volume-fill/fill_bins.py CARVED.msh [...]

For the carved parts that `cargo run --release --example volume_fill -- carve CASE.toml OUT.msh` and
`docs/records/volume-fill/delaunay_packing.py` write (MSH 4.1 with the markers as physical groups).
"""
import sys, numpy as np, meshio
from scipy.spatial import cKDTree
def load(path):
    m = meshio.read(path)
    tets = np.concatenate([b.data[:, :4] for b in m.cells if b.type.startswith('tetra')])
    surf = {}
    for b, g in zip(m.cells, m.cell_data['gmsh:physical']):
        if b.type.startswith('triangle'):
            for mk in np.unique(g):
                surf.setdefault(int(mk), []).append(b.data[g == mk][:, :3].ravel())
    return m.points, tets, {k: np.unique(np.concatenate(v)) for k, v in surf.items()}
edges = [0, 0.05, 0.1, 0.2, 0.4, 0.8, 1e9]
print('bins (distance from the nearest surface vertex):', edges[:-1], '.. inf')
for path in sys.argv[1:]:
    p, t, s = load(path)
    c = p[t].mean(axis=1)
    near = {}
    for mk, name in [(5, 'tail'), (4, 'body'), (1, 'wall')]:
        near[name] = cKDTree(p[s[mk]]).query(c)[0]
    which = np.argmin(np.stack([near['tail'], near['body'], near['wall']]), axis=0)
    dist = np.min(np.stack([near['tail'], near['body'], near['wall']]), axis=0)
    print(path, len(t))
    for k, name in enumerate(['tail', 'body', 'wall']):
        h = np.histogram(dist[which == k], bins=edges)[0]
        print(f"  nearest {name}: {h.tolist()} (total {h.sum()})")
