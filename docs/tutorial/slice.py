"""A picture of a helisim run without ParaView: the flow in the plane through the swimmer's axis.

    python3 docs/tutorial/slice.py RUN_DIR OUT.png [--field axial|speed] [--window X0 X1]

Reads RUN_DIR/flow.vtu and RUN_DIR/swimmer.vtu with VTK's own Python package (`pip install vtk
matplotlib`), cuts both with the plane z = 0 (the plane of the swimmer's axis, x along it, y across), and
draws the axial lab-frame velocity (or the speed in the swimmer's frame) with the swimmer's outline.
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import vtk  # noqa: E402
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def cut(path, normal=(0.0, 0.0, 1.0)):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    plane = vtk.vtkPlane()
    plane.SetOrigin(0.0, 0.0, 0.0)
    plane.SetNormal(*normal)
    cutter = vtk.vtkCutter()
    cutter.SetCutFunction(plane)
    cutter.SetInputConnection(reader.GetOutputPort())
    tri = vtk.vtkTriangleFilter()
    tri.SetInputConnection(cutter.GetOutputPort())
    tri.Update()
    return tri.GetOutput()


ap = argparse.ArgumentParser()
ap.add_argument("run")
ap.add_argument("out")
ap.add_argument("--field", choices=["axial", "speed"], default="axial")
ap.add_argument("--window", nargs=2, type=float, default=[-7.0, 6.0])
a = ap.parse_args()

flow = cut(f"{a.run}/flow.vtu")
pts = vtk_to_numpy(flow.GetPoints().GetData())
polys = vtk_to_numpy(flow.GetPolys().GetConnectivityArray()).reshape(-1, 3)
if a.field == "axial":
    v = vtk_to_numpy(flow.GetPointData().GetArray("velocity_lab"))[:, 0]
    label, cmap = "axial velocity, lab frame [f D]", "RdBu_r"
else:
    v = np.linalg.norm(vtk_to_numpy(flow.GetPointData().GetArray("velocity_swimmer_frame")), axis=1)
    label, cmap = "speed in the swimmer's frame [f D]", "viridis"

fig, ax = plt.subplots(figsize=(11, 3.6), dpi=130)
lim = np.abs(v).max() if a.field == "axial" else v.max()
tpc = ax.tripcolor(pts[:, 0], pts[:, 1], polys, v, shading="gouraud", cmap=cmap,
                   vmin=-lim if a.field == "axial" else 0.0, vmax=lim)
outline = cut(f"{a.run}/swimmer.vtu")
op = vtk_to_numpy(outline.GetPoints().GetData())
lines = outline.GetLines()
if lines.GetNumberOfCells():
    seg = vtk_to_numpy(lines.GetConnectivityArray()).reshape(-1, 2)
    for s in seg:
        ax.plot(op[s, 0], op[s, 1], color="k", lw=0.6)
ax.set_xlim(*a.window)
ax.set_aspect("equal")
ax.set_xlabel("x [D]")
ax.set_ylabel("y [D]")
fig.colorbar(tpc, ax=ax, label=label, shrink=0.9)
fig.tight_layout()
fig.savefig(a.out)
print(f"wrote {a.out}")
