"""Helpers for pvpython/pvbatch scripts that use the HSS ParaView plugin.

Run the scripts through scripts/paraview-plugin.sh run -- pvbatch SCRIPT ...,
which sets HSS_PARAVIEW_PLUGIN to the plugin built by
scripts/paraview-plugin.sh build DIR.
"""
import json
import os

from paraview import simple


def load_plugin():
    """Loads the HSS plugin (once) into paraview.simple (simple.HSSCollisionDetection,
    ...) and returns its path."""
    path = os.environ.get("HSS_PARAVIEW_PLUGIN")
    if not path or not os.path.isfile(path):
        raise RuntimeError(
            "HSS_PARAVIEW_PLUGIN does not name the plugin file: run this script "
            "through 'scripts/paraview-plugin.sh run -- pvbatch SCRIPT'")
    if not hasattr(simple, "HSSCollisionDetection"):
        simple.LoadPlugin(path, ns=vars(simple))
    return path


def scene_files(manifest, scene):
    """The .vtu files of a scene of `hss data`'s manifest.json, in object order."""
    with open(manifest) as f:
        m = json.load(f)
    if scene not in m.get("scenes", {}):
        raise RuntimeError("scene %r is not in %s (scenes: %s)"
                           % (scene, manifest, ", ".join(sorted(m.get("scenes", {})))))
    base = os.path.dirname(os.path.abspath(manifest))
    return [os.path.join(base, m["meshes"][name]["file"]) for name in m["scenes"][scene]]


def open_meshes(files):
    """One XML unstructured grid reader per file."""
    readers = []
    for f in files:
        if not os.path.isfile(f):
            raise RuntimeError("mesh file %s does not exist" % f)
        readers.append(simple.XMLUnstructuredGridReader(FileName=[f]))
    return readers


def number_of_ranks():
    from paraview import servermanager
    return servermanager.vtkProcessModule.GetProcessModule().GetNumberOfLocalPartitions()


def contact_tuples(detection):
    """(VertexObject, VertexId, TetObject, TetId) of every contact found by an
    HSSCollisionDetection proxy, gathered from all ranks, sorted."""
    from paraview import servermanager
    from vtkmodules.util.numpy_support import vtk_to_numpy

    data = servermanager.Fetch(detection)
    n = data.GetNumberOfPoints()
    if n == 0:
        return []
    pd = data.GetPointData()
    cols = [vtk_to_numpy(pd.GetArray(a)).tolist()
            for a in ("VertexObject", "VertexId", "TetObject", "TetId")]
    return sorted(zip(*cols))
