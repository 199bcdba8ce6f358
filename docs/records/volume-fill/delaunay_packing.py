"""How many tetrahedra a Delaunay volume mesher needs for the same region at the same edges.

    cargo run --release --example volume_fill -- carve CASE.toml carved.msh
    python3 docs/records/volume-fill/delaunay_packing.py carved.msh [ALGORITHM [SCALE [OUT.msh]]]

Reads the carved part of a shelled swimmer mesh (everything outside the offset tube), keeps its
boundary triangles as they are, and asks gmsh (pip package `gmsh`; ALGORITHM 1 = Delaunay,
10 = HXT; default both) to fill the same volume with tetrahedra whose edges follow the bisection
mesh's own local edge length: the mean length of the edges at each vertex, interpolated by
inverse distances over the 8 nearest vertices, times SCALE (default 1). Prints, for both meshes, the tetrahedra, the mean
edge over the target at the centroids (1: the target), the sum of the cubes of that ratio (the
tetrahedra the mesh would need with its edges on the target, at its own shapes), the volume over the cube of the mean edge
relative to a regular tetrahedron's (docs/records/volume-fill/element_shape.py), and the dihedral range.
With OUT.msh, writes gmsh's mesh as 10-node tetrahedra for `examples/volume_fill.rs`: the
boundary triangles with their markers and curved mid-nodes as read, every other mid-node at its
edge's midpoint.
"""
import sys, time
import numpy as np, meshio, gmsh
from scipy.spatial import cKDTree

PAIRS = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]


def shape(points, tets):
    p = points[tets]
    e = [p[:, j] - p[:, i] for i, j in PAIRS]
    length = np.stack([np.linalg.norm(x, axis=1) for x in e], axis=1)
    vol = np.abs(np.einsum('ij,ij->i', e[0], np.cross(e[1], e[2]))) / 6
    eff = vol / length.mean(axis=1) ** 3 * 6 * np.sqrt(2)
    return p.mean(axis=1), length.mean(axis=1), eff, vol


def dihedrals(points, tets):
    p = points[tets]
    angles = []
    # the angle at edge (i, j) between the faces (i, j, k) and (i, j, l)
    for (i, j), (k, l) in zip(PAIRS, [(2, 3), (1, 3), (1, 2), (0, 3), (0, 2), (0, 1)]):
        e = p[:, j] - p[:, i]
        n1 = np.cross(e, p[:, k] - p[:, i])
        n2 = np.cross(e, p[:, l] - p[:, i])
        c = np.einsum('ij,ij->i', n1, n2) / (np.linalg.norm(n1, axis=1) * np.linalg.norm(n2, axis=1))
        angles.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    a = np.stack(angles, axis=1)
    return a.min(), a.max()


def report(name, points, tets, target):
    c, mean_edge, eff, vol = shape(points, tets)
    ratio = mean_edge / target(c)
    lo, hi = dihedrals(points, tets)
    # Each element of mean edge l stands for (l / target)^3 elements of its shape with the
    # target's edges: the count this mesher would need with its edges on the target.
    at_target = (ratio ** 3).sum()
    print(f"{name}: {len(tets)} tets, volume {vol.sum():.4f}, mean edge / target: mean {ratio.mean():.3f} "
          f"median {np.median(ratio):.3f}, shape mean {eff.mean():.3f}, dihedral {lo:.2f}..{hi:.2f}, "
          f"tets with its edges on the target {at_target:.0f}")
    return len(tets), at_target


def write_quadratic(path, xyz, gtets):
    # helisim's surface vertices, found by position (gmsh may renumber nodes), keep their index, so the
    # boundary's own curved mid-nodes apply.
    surface = np.unique(tris)
    distance, nearest = cKDTree(points[surface]).query(xyz)
    ours = np.where(distance < 1e-12, surface[nearest], -1)
    fresh = [np.asarray(p) for p in xyz]
    index = {}
    out = [np.asarray(points[i]) for i in range(len(points))]
    vertex = np.empty(len(xyz), dtype=np.int64)
    for k in range(len(xyz)):
        if ours[k] >= 0:
            vertex[k] = ours[k]
        else:
            vertex[k] = len(out)
            out.append(fresh[k])
    quadratic = []
    for t in gtets:
        v = vertex[t]
        a, b, c, e = (np.asarray(out[k]) for k in v)
        if np.dot(b - a, np.cross(c - a, e - a)) < 0:  # positively oriented, as TetMesh wants
            v = v[[0, 2, 1, 3]]
        row = list(v)
        for i, j in [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]:  # VTK's edge order
            key = (min(v[i], v[j]), max(v[i], v[j]))
            node = boundary_mid.get(key)
            if node is None:
                node = index.get(key)
            if node is None:
                node = len(out)
                out.append(0.5 * (out[v[i]] + out[v[j]]))
                index[key] = node
            row.append(node)
        quadratic.append(row)
    write_msh41(path, np.array(out), np.array(quadratic))


def write_msh41(path, nodes, quadratic):
    # The layout of meshing::gmsh::write_msh: a surface entity per marker, one volume; gmsh orders
    # a 10-node tetrahedron's last two edge nodes (2,3), (1,3), VTK (1,3), (2,3).
    faces = {}
    for b, marker in zip(m.cells, m.cell_data["gmsh:physical"]):
        if b.type == "triangle6":
            for row, g in zip(b.data, marker):
                faces.setdefault(int(g), []).append(row)
    with open(path + ".part", "w") as f:
        f.write("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 %d 1\n" % len(faces))
        for g in faces:
            f.write("%d 0 0 0 0 0 0 1 %d 0\n" % (g, g))
        f.write("1 0 0 0 0 0 0 1 100 %d %s\n$EndEntities\n" % (len(faces), " ".join(str(g) for g in faces)))
        n = len(nodes)
        f.write("$Nodes\n1 %d 1 %d\n3 1 0 %d\n" % (n, n, n))
        f.write("".join("%d\n" % (i + 1) for i in range(n)))
        f.write("".join("%.17e %.17e %.17e\n" % tuple(x) for x in nodes))
        total = sum(len(v) for v in faces.values()) + len(quadratic)
        f.write("$EndNodes\n$Elements\n%d %d 1 %d\n" % (len(faces) + 1, total, total))
        tag = 1
        for g, rows in faces.items():
            f.write("2 %d 9 %d\n" % (g, len(rows)))
            for row in rows:
                f.write("%d %s\n" % (tag, " ".join(str(k + 1) for k in row)))
                tag += 1
        f.write("3 1 11 %d\n" % len(quadratic))
        for row in quadratic[:, [0, 1, 2, 3, 4, 5, 6, 7, 9, 8]]:
            f.write("%d %s\n" % (tag, " ".join(str(k + 1) for k in row)))
            tag += 1
        f.write("$EndElements\n")
    __import__("os").replace(path + ".part", path)


m = meshio.read(sys.argv[1])
tets = np.concatenate([b.data[:, :4] for b in m.cells if b.type.startswith('tetra')]).astype(np.int64)
tris = np.concatenate([b.data[:, :3] for b in m.cells if b.type.startswith('triangle')]).astype(np.int64)
boundary_mid = {}
for b in m.cells:
    if b.type == "triangle6":
        for row in b.data:
            for (i, j), k in zip([(0, 1), (1, 2), (2, 0)], [3, 4, 5]):
                boundary_mid[(min(row[i], row[j]), max(row[i], row[j]))] = int(row[k])
used = np.unique(tets)
points = m.points
edges = np.unique(np.sort(np.concatenate([tets[:, [i, j]] for i, j in PAIRS]), axis=1), axis=0)
lengths = np.linalg.norm(points[edges[:, 1]] - points[edges[:, 0]], axis=1)
total = np.bincount(edges.ravel(), weights=np.repeat(lengths, 2), minlength=len(points))
count = np.bincount(edges.ravel(), minlength=len(points))
local = total[used] / count[used]
tree = cKDTree(points[used])

# Connected parts of the boundary, by shared vertices (a union-find over the triangles' edges).
root = np.arange(len(points))
def find(i):
    while root[i] != i:
        root[i] = root[root[i]]
        i = root[i]
    return i
for a, b, c in tris:
    for u, v in ((a, b), (b, c)):
        ru, rv = find(u), find(v)
        if ru != rv:
            root[max(ru, rv)] = min(ru, rv)
labels = np.array([find(t[0]) for t in tris])
parts = [tris[labels == l] for l in np.unique(labels)]
parts.sort(key=lambda t: -np.ptp(points[t.ravel(), 0]))
print(f"boundary: {len(tris)} triangles in {len(parts)} parts " + ", ".join(str(len(p)) for p in parts))


def target(x):
    d, k = tree.query(np.atleast_2d(x), k=8)
    w = 1.0 / np.maximum(d, 1e-9) ** 2
    return (w * local[k]).sum(axis=1) / w.sum(axis=1)


base = report("bisection mesh", points, tets, target)
algorithms = [int(sys.argv[2])] if len(sys.argv) > 2 else [1, 10]
scale = float(sys.argv[3]) if len(sys.argv) > 3 else 1.0
for algorithm in algorithms:
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", int(__import__("os").environ.get("GMSH_VERBOSE", "0")))
    gmsh.option.setNumber("General.NumThreads", 2)
    gmsh.model.add("carved")
    # One discrete surface per connected part of the boundary (the channel; the swimmer with its
    # offset tube), the largest the outer one: a single surface loop would fill the holes.
    for tag, part in enumerate(parts, start=1):
        gmsh.model.addDiscreteEntity(2, tag)
        nodes = np.unique(part)
        gmsh.model.mesh.addNodes(2, tag, (nodes + 1).tolist(), points[nodes].ravel().tolist())
        gmsh.model.mesh.addElementsByType(tag, 2, [], (part.ravel() + 1).tolist())
    loops = [gmsh.model.geo.addSurfaceLoop([tag]) for tag in range(1, len(parts) + 1)]
    gmsh.model.geo.addVolume(loops)
    gmsh.model.geo.synchronize()
    for key, value in [("MeshSizeFromPoints", 0), ("MeshSizeExtendFromBoundary", 0), ("MeshSizeFromCurvature", 0),
                       ("Algorithm3D", algorithm), ("Optimize", 1)]:
        gmsh.option.setNumber("Mesh." + key, value)
    # More of gmsh's options, e.g. GMSH_OPTIONS=OptimizeNetgen=1 (its sliver-removing optimiser).
    for item in filter(None, __import__("os").environ.get("GMSH_OPTIONS", "").split(",")):
        key, value = item.split("=")
        gmsh.option.setNumber("Mesh." + key, float(value))
    gmsh.model.mesh.setSizeCallback(lambda dim, tag, x, y, z, lc: scale * float(target([x, y, z])[0]))
    t = time.time()
    gmsh.model.mesh.generate(3)
    seconds = time.time() - t
    tags, coords, _ = gmsh.model.mesh.getNodes()
    at = np.zeros(int(tags.max()) + 1, dtype=np.int64)
    at[tags.astype(np.int64)] = np.arange(len(tags))
    xyz = coords.reshape(-1, 3)
    _, nodes = gmsh.model.mesh.getElementsByType(4)
    gtets = at[nodes.astype(np.int64).reshape(-1, 4)]
    n, n_at = report(f"gmsh {gmsh.__version__} Algorithm3D={algorithm} ({seconds:.1f} s)", xyz, gtets, target)
    print(f"  gmsh / bisection: {n / base[0]:.3f} as meshed, {n_at / base[1]:.3f} with both meshes' edges on the target")
    if len(sys.argv) > 4:
        write_quadratic(sys.argv[4], xyz, gtets)
    gmsh.finalize()
