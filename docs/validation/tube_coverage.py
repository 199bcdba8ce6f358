"""How many times the tail surface of a mesh covers the exact helical tube.

    helisim mesh CASE.toml -o x.vtu --msh x.msh
    python3 docs/validation/tube_coverage.py x.msh AMPLITUDE WAVELENGTH [RAMP_WIDTH=0.3] [RADIUS=0.05]

For a tail at phase 0 on the axis (the centre line `(-s, B(s) cos ks, B(s) sin ks)`, `B(s) = B (1 -
exp(-(s/s0)^2))`, as the mesher's left-handed tube; meshing/src/helix.rs). Every tail triangle
(the msh file's fifth triangle6 block) is sub-sampled (144 points per face); each point's centre-line
parameter `s` comes from Newton's method on `(x - c(s)) . c'(s) = 0`. Printed: the P2 area of the
points with `s` in a window against the exact `2 pi r |c'(s)|` integral, and the ratio of P2 area to
exact area in bins of `(s, phi)` (phi about the centre line from a frame of e_y): 1 where the surface
is covered once, about 2 where it is covered twice (docs/meshing.md, "The grading of the shelled mesh").
Also printed, for the faces and nodes with `s` in 0.5..(L - 0.5): the nodes' distance from the centre
line (the filament radius where they lie on the tube), the faces whose normal out of the fluid
(oriented by the face's tetrahedron) points away from the centre line, the surface edges not shared
by exactly two tail faces, and the faces' angular span around the centre line.
"""
import collections
import sys
import meshio
import numpy as np

path = sys.argv[1]
B0, lam = float(sys.argv[2]), float(sys.argv[3])
s0 = float(sys.argv[4]) if len(sys.argv) > 4 else 0.3
R = float(sys.argv[5]) if len(sys.argv) > 5 else 0.05
k = 2 * np.pi / lam
m = meshio.read(path)
P = m.points
tri = [c.data for c in m.cells if c.type == 'triangle6'][4]

n = 12
pts = []
for i in range(n):
    for j in range(n - i):
        pts.append(((i + 1 / 3) / n, (j + 1 / 3) / n))
        if i + j < n - 1:
            pts.append(((i + 2 / 3) / n, (j + 2 / 3) / n))
pts = np.array(pts)
w = np.full(len(pts), 0.5 / n / n)
r, t = pts[:, 0], pts[:, 1]
l = 1 - r - t
# gmsh triangle6: vertices 0, 1, 2, then the mid-nodes of 0-1, 1-2, 2-0.
N = np.stack([l * (2 * l - 1), r * (2 * r - 1), t * (2 * t - 1), 4 * l * r, 4 * r * t, 4 * t * l], 1)
dr = np.stack([-(4 * l - 1), 4 * r - 1, 0 * r, 4 * (l - r), 4 * t, -4 * t], 1)
dt = np.stack([-(4 * l - 1), 0 * r, 4 * t - 1, -4 * r, 4 * r, 4 * (l - t)], 1)
X = P[tri]
Q = np.einsum('qk,fkd->fqd', N, X)
J = np.linalg.norm(np.cross(np.einsum('qk,fkd->fqd', dr, X), np.einsum('qk,fkd->fqd', dt, X)), axis=2) * w[None, :]


def c(s):
    b = B0 * (1 - np.exp(-(s / s0) ** 2))
    return np.stack([-s, b * np.cos(k * s), b * np.sin(k * s)], -1)


def dc(s):
    b = B0 * (1 - np.exp(-(s / s0) ** 2))
    db = B0 * 2 * s / s0 ** 2 * np.exp(-(s / s0) ** 2)
    return np.stack([-np.ones_like(s), db * np.cos(k * s) - b * k * np.sin(k * s), db * np.sin(k * s) + b * k * np.cos(k * s)], -1)


S = -Q[..., 0]
for _ in range(30):
    h = 1e-6
    f = lambda s: ((Q - c(s)) * dc(s)).sum(-1)
    fs = f(S)
    S = S - fs / ((f(S + h) - fs) / h)
length = -P[np.unique(tri)][:, 0].min()
a, b = 0.2 * length, 0.7 * length
sel = (S > a) & (S < b)
ss = np.linspace(a, b, 20001)
exact = np.trapezoid(2 * np.pi * R * np.linalg.norm(dc(ss), axis=1), ss)
print(f"{path}: s in {a:.2f}..{b:.2f}: P2 area {J[sel].sum():.6f}, exact {exact:.6f}, {J[sel].sum() / exact - 1:+.2e}")
T = dc(S)
T /= np.linalg.norm(T, axis=-1)[..., None]
ey = np.array([0, 1.0, 0])
N1 = ey - (T @ ey)[..., None] * T
N1 /= np.linalg.norm(N1, axis=-1)[..., None]
N2 = np.cross(T, N1)
V = Q - c(S)
PHI = np.arctan2((V * N2).sum(-1), (V * N1).sum(-1))
nb = int(round((b - a) / 0.02))
H, se, pe = np.histogram2d(S[sel], PHI[sel], bins=[nb, 36], range=[[a, b], [-np.pi, np.pi]], weights=J[sel])
ex = R * np.linalg.norm(dc(0.5 * (se[1:] + se[:-1])), axis=1)[:, None] * (b - a) / nb * (2 * np.pi / 36)
ratio = H / ex
print(f"bins of 0.02 x 10 degrees: ratio {ratio.min():.2f}..{ratio.max():.2f}, {(ratio > 1.5).sum()} bins above 1.5")
for i, j in np.argwhere(ratio > 1.5)[:10]:
    print(f"  s {se[i]:.2f}, phi {np.degrees(pe[j]):.0f} deg: {ratio[i, j]:.2f}")

# Nodes, faces, edges and spans away from the root and the tip.
vs = np.unique(tri)
Sv = -P[vs, 0]
for _ in range(30):
    h = 1e-6
    g = lambda s: ((P[vs] - c(s)) * dc(s)).sum(-1)
    gs = g(Sv)
    Sv = Sv - gs / ((g(Sv + h) - gs) / h)
s_of = dict(zip(vs, Sv))
mid = (Sv > 0.5) & (Sv < length - 0.5)
dist = np.linalg.norm(P[vs] - c(Sv), axis=1)[mid]
print(f"nodes with s in 0.5..{length - 0.5:.2f}: distance from the centre line {dist.min():.9f}..{dist.max():.9f}")
tets = [c_.data for c_ in m.cells if c_.type == 'tetra10'][0][:, :4]
wanted = {tuple(sorted(t[:3])) for t in tri}
opposite = {}
for t in tets:
    for i in range(4):
        f = tuple(sorted(np.delete(t, i)))
        if f in wanted:
            opposite[f] = t[i]
inner = [t for t in tri if all(0.5 < s_of[v] < length - 0.5 for v in t[:3])]
away = 0
for t in inner:
    a_, b_, c3 = P[t[:3]]
    nrm = np.cross(b_ - a_, c3 - a_)
    if nrm @ (P[opposite[tuple(sorted(t[:3]))]] - a_) > 0:
        nrm = -nrm
    g3 = (a_ + b_ + c3) / 3
    sg = np.mean([s_of[v] for v in t[:3]])
    for _ in range(30):
        fg = (g3 - c(np.array(sg))) @ dc(np.array(sg))
        fh = (g3 - c(np.array(sg + 1e-6))) @ dc(np.array(sg + 1e-6))
        sg -= fg / ((fh - fg) / 1e-6)
    away += nrm @ (c(np.array(sg)) - g3) <= 0
edges = collections.Counter(tuple(sorted(e)) for t in tri for e in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
print(f"{len(inner)} faces: {away} facing away from the centre line; surface edges with other than 2 faces: "
      f"{sum(1 for n_ in edges.values() if n_ != 2)} (the root's rim has 1)")
spans = []
for t in inner:
    x3 = P[t[:3]]
    s3 = np.array([s_of[v] for v in t[:3]])
    t3 = dc(s3)
    t3 /= np.linalg.norm(t3, axis=1)[:, None]
    n1 = ey - (t3 @ ey)[:, None] * t3
    n1 /= np.linalg.norm(n1, axis=1)[:, None]
    v3 = x3 - c(s3)
    ph = np.sort(np.degrees(np.arctan2((v3 * np.cross(t3, n1)).sum(1), (v3 * n1).sum(1))))
    spans.append(360 - np.diff(np.concatenate([ph, [ph[0] + 360]])).max())
spans = np.array(spans)
print(f"angular span around the centre line: max {spans.max():.1f} degrees, {(spans > 60).sum()} faces above 60")
