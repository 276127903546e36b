"""vtkHSSCollisionDetection -> vtkHSSCollisionResponse from Python (package hss)
on the meshes of `hss data`: the sphere tool pushed into the kidney through a
vtkTransformFilter; a response fed the detection filter's contacts gives the
same organs and feedback force as one that detects itself, and contacts with
a vertex id out of range are refused with the problem named."""
import argparse
import math
import os
import sys

import hss  # noqa: F401  (registers the HSS modules)
from hss.hssFiltersCollision import vtkHSSCollisionDetection
from hss.hssFiltersResponse import vtkHSSCollisionResponse
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonDataModel import vtkPolyData
from vtkmodules.vtkCommonTransforms import vtkTransform
from vtkmodules.vtkFiltersGeneral import vtkTransformFilter
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader


def read(data, name):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(data, name + ".vtu"))
    r.Update()
    g = r.GetOutput()
    assert g.GetNumberOfPoints() > 0, "cannot read %s.vtu in %s" % (name, data)
    return g


def push_direction(tool, organs):
    n = tool.GetNumberOfPoints()
    c = [sum(tool.GetPoint(i)[k] for i in range(n)) / n for k in range(3)]
    best, target = 1e300, None
    for g in organs:
        for i in range(g.GetNumberOfPoints()):
            p = g.GetPoint(i)
            d = math.dist(p, c)
            if d < best:
                best, target = d, p
    return [(target[k] - c[k]) / best for k in range(3)]


def response(organs, tool_port):
    f = vtkHSSCollisionResponse()
    for g in organs:
        f.AddInputDataObject(0, g)
    f.SetToolConnection(tool_port)
    f.SetDeformation("contact")
    f.SetFeedback("spring")
    f.SetTimeStep(0.001)
    f.SetNumberOfSteps(1)
    f.SetForceThreshold(2.0)
    f.SetParameter("integrator.iterations", "1")
    return f


def points(multiblock):
    out = []
    for b in range(multiblock.GetNumberOfBlocks()):
        g = multiblock.GetBlock(b)
        out.extend(g.GetPoint(i) for i in range(g.GetNumberOfPoints()))
    return out


def error_observer(messages):
    @calldata_type(VTK_STRING)
    def on_error(obj, event, message):
        messages.append(message)

    return on_error


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True)
    args = ap.parse_args()
    kidney, tumour, tool = (read(args.data, n) for n in ("kidney", "tumour", "tool"))
    organs = [kidney, tumour]
    direction = push_direction(tool, organs)
    move = vtkTransform()
    moved = vtkTransformFilter()
    moved.SetInputData(tool)
    moved.SetTransform(move)

    own = response(organs, moved.GetOutputPort())
    piped = response(organs, moved.GetOutputPort())
    detect = vtkHSSCollisionDetection()
    detect.SetThreaded(False)
    piped.SetContactsConnection(detect.GetOutputPort(0))

    worst_points = worst_force = 0.0
    touching = 0
    deepest = 0.0
    for u in range(140):
        # 0.05 m/s at 1 ms per update, from 4 mm along the path (short of the organ)
        s = 5e-5 * (80 + u + 1)
        move.Identity()
        move.Translate(*(s * d for d in direction))
        moved.Update()
        own.Update()
        # Detection on the state the piped response steps from: its last
        # output's organs (the inputs at first), then the moved tool.
        detect.RemoveAllInputConnections(0)
        state = organs if u == 0 else [piped.GetOutput().GetBlock(b) for b in range(2)]
        for g in state:
            detect.AddInputData(0, g)
        detect.AddInputConnection(0, moved.GetOutputPort())
        piped.Update()
        assert piped.GetUsedExternalContacts() and not own.GetUsedExternalContacts()
        a, b = points(own.GetOutput()), points(piped.GetOutput())
        assert len(a) == len(b)
        worst_points = max([worst_points] + [abs(x - y) for p, q in zip(a, b) for x, y in zip(p, q)])
        fa, fb = own.GetFeedbackForce(), piped.GetFeedbackForce()
        worst_force = max([worst_force] + [abs(x - y) for x, y in zip(fa, fb)])
        assert own.GetNumberOfContacts() == piped.GetNumberOfContacts(), u
        touching += own.GetNumberOfContacts() > 0
        for o in range(len(organs)):
            disp = piped.GetOutput().GetBlock(o).GetPointData().GetArray("Displacement")
            deepest = max([deepest] + [math.sqrt(sum(x * x for x in disp.GetTuple3(i)))
                                       for i in range(disp.GetNumberOfTuples())])
    assert worst_points <= 1e-12, "organs differ by %g m" % worst_points
    assert worst_force <= 1e-12, "feedback differs by %g N" % worst_force
    assert touching > 80, "the tool touched the organ in only %d updates" % touching
    assert 1e-3 < deepest < 0.05, "organ displacement %g m" % deepest

    # Bad contacts: a vertex id out of range is named, and the step is refused.
    messages = []
    observer = error_observer(messages)
    piped.AddObserver(vtkCommand.ErrorEvent, observer)
    piped.GetExecutive().AddObserver(vtkCommand.ErrorEvent, observer)
    detect.Update()
    bad = vtkPolyData()
    bad.DeepCopy(detect.GetOutput())
    assert bad.GetNumberOfPoints() > 0, "no contacts to spoil"
    bad.GetPointData().GetArray("VertexId").SetComponent(0, 0, 123456)
    piped.SetContactsData(bad)
    t = piped.GetSimulationTime()
    piped.Update()
    assert any("vertex id 123456 out of range" in m for m in messages), messages
    assert piped.GetSimulationTime() == t
    print("ok: %d updates in contact, organs equal to %.3g m, displacement up to %.3g mm"
          % (touching, worst_points, deepest * 1e3))
    return 0


if __name__ == "__main__":
    sys.exit(main())
