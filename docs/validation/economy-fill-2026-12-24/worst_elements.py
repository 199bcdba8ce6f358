"""The 12 worst tetrahedra of a helisim .vtu by minimum dihedral angle, with their distance to the filament.

    python3 worst_elements.py x.vtu   (reads x.vtu and x.boundary.vtu; meshio, numpy, scipy)
"""
import meshio, numpy as np, sys
m=meshio.read(sys.argv[1])
t=m.cells_dict["tetra10"][:,:4].astype(np.int64); p=m.points
P=p[t]
def dihedrals(P):
    out=[]
    pairs=[(0,1,2,3),(0,2,1,3),(0,3,1,2),(1,2,0,3),(1,3,0,2),(2,3,0,1)]
    for a,b,c,d in pairs:
        e=P[:,b]-P[:,a]
        n1=np.cross(e,P[:,c]-P[:,a]); n2=np.cross(e,P[:,d]-P[:,a])
        cos=(n1*n2).sum(1)/np.linalg.norm(n1,axis=1)/np.linalg.norm(n2,axis=1)
        out.append(np.degrees(np.arccos(np.clip(cos,-1,1))))
    return np.array(out).T
D=dihedrals(P)
mn=D.min(1)
idx=np.argsort(mn)[:12]
# boundary vertices
b=m.cells_dict.get("triangle6")
for i in idx:
    c=P[i].mean(0)
    print(i, f"{mn[i]:.2f} {D[i].max():.2f}", np.round(c,3), "r=",round(float(np.hypot(c[1],c[2])),3))
reg=m.cell_data_dict["region"]["tetra10"].ravel()
print("regions", np.unique(reg, return_counts=True))
for i in idx: print(i, reg[i])
from scipy.spatial import cKDTree
bm=meshio.read(sys.argv[1].replace('.vtu','.boundary.vtu'))
tri=bm.cells_dict["triangle6"][:,:3].astype(np.int64); mk=bm.cell_data_dict["marker"]["triangle6"].ravel().astype(int)
tailpts=bm.points[np.unique(tri[mk==5])]
tree=cKDTree(tailpts)
for i in idx:
    c=P[i].mean(0); d,_=tree.query(c)
    dv=[tree.query(q)[0] for q in P[i]]
    print(i, f"{mn[i]:.2f}", "centroid to filament surface", round(d,3), "vertices", np.round(dv,3))
