"""hss from Python: a triangulated sphere source -> vtkHSSTetGenMesher in a
pipeline, checked with vtkHSSTetQuality; then a bad surface gives an error."""
import math
import sys

import hss
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkFiltersCore import vtkTriangleFilter
from vtkmodules.vtkFiltersSources import vtkSphereSource


def main():
    sphere = vtkSphereSource()
    sphere.SetRadius(0.02)  # metres
    sphere.SetThetaResolution(12)
    sphere.SetPhiResolution(12)
    tri = vtkTriangleFilter()
    tri.SetInputConnection(sphere.GetOutputPort())

    mesher = hss.vtkHSSTetGenMesher()
    mesher.SetInputConnection(tri.GetOutputPort())
    mesher.SetRadiusEdgeRatio(2.0)
    mesher.SetMaxTetVolume(1e-7)
    mesher.Update()
    grid = mesher.GetOutput()
    assert mesher.GetErrorMessage() == "", mesher.GetErrorMessage()
    ntets = grid.GetNumberOfCells()
    print("switches", mesher.GetSwitches(), "points", grid.GetNumberOfPoints(), "tets", ntets)
    # The sphere holds about 3.2e-5 m^3, so a 1e-7 bound needs > 300 tets.
    assert ntets > 300, ntets

    quality = hss.vtkHSSTetQuality()
    assert quality.Compute(grid)
    assert quality.GetNumberOfTets() == ntets
    assert quality.GetInverted() == 0 and quality.GetDegenerate() == 0
    assert quality.GetMinDihedralDeg() > 0.0
    volume = quality.GetTotalVolume()
    assert 0.8 * 4.0 / 3.0 * math.pi * 0.02**3 < volume < 4.0 / 3.0 * math.pi * 0.02**3

    # Coarser bound, fewer tets.
    mesher.SetMaxTetVolume(1e-6)
    mesher.Update()
    assert 0 < mesher.GetOutput().GetNumberOfCells() < ntets

    # An open surface (the sphere's points only, no triangles) is an error.
    errors = []
    bad = hss.vtkHSSTetGenMesher()
    bad.AddObserver(vtkCommand.ErrorEvent, lambda obj, ev: errors.append(ev))
    bad.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda obj, ev: errors.append(ev))
    sphere.Update()
    pts_only = sphere.GetOutput().NewInstance()
    pts_only.SetPoints(sphere.GetOutput().GetPoints())
    bad.SetInputData(pts_only)
    bad.Update()
    assert errors, "no error reported"
    assert "empty input" in bad.GetErrorMessage(), bad.GetErrorMessage()
    assert bad.GetOutput().GetNumberOfCells() == 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
