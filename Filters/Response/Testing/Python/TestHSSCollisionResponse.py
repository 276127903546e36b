"""vtkHSSCollisionResponse from Python: a block fixed at its base, a cube tool
pushed into it through a vtkTransformFilter pipeline."""
import math
import sys

import hss  # noqa: F401  (registers the HSS modules)
from hss.hssFiltersResponse import vtkHSSCollisionResponse
from vtkmodules.vtkCommonCore import vtkPoints, vtkUnsignedCharArray
from vtkmodules.vtkCommonDataModel import VTK_TETRA, vtkUnstructuredGrid
from vtkmodules.vtkCommonTransforms import vtkTransform
from vtkmodules.vtkFiltersGeneral import vtkTransformFilter


def block(n, h, origin, fix_base):
    """n^3 cubes of edge h, 6 tets each (Kuhn subdivision)."""
    g = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetDataTypeToDouble()
    p = n + 1
    for k in range(p):
        for j in range(p):
            for i in range(p):
                pts.InsertNextPoint(origin[0] + i * h, origin[1] + j * h, origin[2] + k * h)
    g.SetPoints(pts)
    idx = lambda i, j, k: i + p * (j + p * k)
    for k in range(n):
        for j in range(n):
            for i in range(n):
                for path in ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)):
                    c = [i, j, k]
                    ids = [idx(*c)]
                    for s in path:
                        c[s] += 1
                        ids.append(idx(*c))
                    g.InsertNextCell(VTK_TETRA, 4, ids)
    if fix_base:
        fixed = vtkUnsignedCharArray()
        fixed.SetName("Fixed")
        for q in range(g.GetNumberOfPoints()):
            fixed.InsertNextValue(1 if g.GetPoint(q)[2] == 0.0 else 0)
        g.GetPointData().AddArray(fixed)
    return g


def main():
    organ = block(4, 0.005, (0, 0, 0), True)
    tool = block(1, 0.004, (0.008, 0.008, 0.0205), False)
    move = vtkTransform()
    tf = vtkTransformFilter()
    tf.SetInputData(tool)
    tf.SetTransform(move)
    f = vtkHSSCollisionResponse()
    f.SetInputData(0, organ)
    f.SetToolConnection(tf.GetOutputPort())
    f.SetDeformation("contact")
    f.SetFeedback("spring")
    f.SetTimeStep(0.001)
    f.SetNumberOfSteps(5)
    f.SetForceThreshold(2.0)
    felt = 0.0
    deepest = 0.0
    for u in range(40):
        move.Identity()
        move.Translate(0, 0, -0.0001 * u)
        f.Update()
        out = f.GetOutput()
        assert out.GetNumberOfBlocks() == 2, out.GetNumberOfBlocks()
        g = out.GetBlock(0)
        disp = g.GetPointData().GetArray("Displacement")
        force = g.GetPointData().GetArray("ContactForce")
        assert disp is not None and force is not None
        for q in range(g.GetNumberOfPoints()):
            d = disp.GetTuple3(q)
            assert all(math.isfinite(x) for x in d + force.GetTuple3(q))
            deepest = max(deepest, -d[2])
        dev = out.GetFieldData().GetArray("DeviceForce").GetTuple3(0)
        fb = out.GetFieldData().GetArray("FeedbackForce").GetTuple3(0)
        assert math.sqrt(sum(x * x for x in dev)) <= 2.0 + 1e-12, dev
        felt = max(felt, math.sqrt(sum(x * x for x in fb)))
    assert f.GetNumberOfContacts() > 0, "the tool never touched the block"
    assert deepest > 1e-4, "the block was not pushed down: %g" % deepest
    assert felt > 0, "no feedback force"
    pen = out.GetFieldData().GetArray("PenetrationAfter").GetValue(0)
    assert pen < 1e-5, "contact response left %g m" % pen
    # The cost of that accuracy sits next to it.
    fd = out.GetFieldData()
    for name in ("DetectMs", "PreprocessMs", "DeformMs", "FeedbackMs", "StepMs"):
        a = fd.GetArray(name)
        assert a is not None, "no %s in the field data" % name
        assert math.isfinite(a.GetValue(0)) and a.GetValue(0) >= 0, "%s = %r" % (name, a.GetValue(0))
    assert fd.GetArray("StepMs").GetValue(0) >= fd.GetArray("DeformMs").GetValue(0)
    print("ok: pushed %.3g mm, felt up to %.3g N" % (deepest * 1e3, felt))
    return 0


if __name__ == "__main__":
    sys.exit(main())
