"""vtkHSSCollisionDetection from Python: two overlapping tet cubes, three
methods agree, the arrays are there, and the pair mask removes contacts."""
import sys

import hss
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_TETRA, vtkUnstructuredGrid
from vtkmodules.vtkFiltersCore import vtkAppendFilter  # noqa: F401 (pipeline modules load)


def cube(n, size, offset):
    pts = vtkPoints()
    pts.SetDataTypeToDouble()
    h = size / (n - 1)
    for k in range(n):
        for j in range(n):
            for i in range(n):
                pts.InsertNextPoint(i * h + offset[0], j * h + offset[1], k * h + offset[2])
    g = vtkUnstructuredGrid()
    g.SetPoints(pts)

    def idx(i, j, k):
        return i + n * (j + n * k)

    for k in range(n - 1):
        for j in range(n - 1):
            for i in range(n - 1):
                v = [idx(i, j, k), idx(i + 1, j, k), idx(i + 1, j + 1, k), idx(i, j + 1, k),
                     idx(i, j, k + 1), idx(i + 1, j, k + 1), idx(i + 1, j + 1, k + 1),
                     idx(i, j + 1, k + 1)]
                for a, b in [(1, 2), (2, 3), (3, 7), (7, 4), (4, 5), (5, 1)]:
                    g.InsertNextCell(VTK_TETRA, 4, [v[0], v[a], v[b], v[6]])
    return g


def main():
    grids = [cube(4, 1.0, (0, 0, 0)), cube(4, 1.0, (0.45, 0.3, 0.2)), cube(3, 0.5, (0.8, 0.8, 0.8))]
    f = hss.vtkHSSCollisionDetection()
    for g in grids:
        f.AddInputData(g)
    counts = {}
    for name, setter in (("hierarchical", f.SetMethodToHierarchical),
                         ("uniform", f.SetMethodToUniform),
                         ("brute", f.SetMethodToBruteForce)):
        setter()
        f.Update()
        counts[name] = f.GetOutput().GetNumberOfPoints()
    print("contacts per method:", counts)
    assert counts["brute"] > 0, "overlapping cubes must collide"
    assert len(set(counts.values())) == 1, counts
    out = f.GetOutput()
    for name in ("VertexObject", "VertexId", "TetObject", "TetId", "Barycentric"):
        assert out.GetPointData().GetArray(name) is not None, name
    assert out.GetFieldData().GetArray("TotalMs") is not None
    blocks = f.GetCollidingObjects()
    assert blocks.GetNumberOfBlocks() == 3
    colliding = blocks.GetBlock(1).GetCellData().GetArray("CollidingTet")
    assert colliding is not None and colliding.GetRange()[1] == 1
    f.SetObjectPairs("0-1")
    f.Update()
    only01 = f.GetOutput().GetNumberOfPoints()
    assert 0 < only01 < counts["brute"], (only01, counts)
    return 0


if __name__ == "__main__":
    sys.exit(main())
