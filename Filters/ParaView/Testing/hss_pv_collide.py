"""pvbatch: HSSCollisionDetection on a scene of `hss data`, on any number of
MPI ranks; writes the gathered contacts as CSV and a JSON summary.

  scripts/paraview-plugin.sh run -- mpirun -np N pvbatch hss_pv_collide.py \
      --manifest DATA/manifest.json --scene B --csv OUT.csv --json OUT.json
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import hss_paraview  # noqa: E402
from paraview import simple  # noqa: E402

METHODS = {"hierarchical": 0, "uniform": 1, "brute": 2}

p = argparse.ArgumentParser()
p.add_argument("--manifest", required=True)
p.add_argument("--scene", required=True)
p.add_argument("--method", choices=sorted(METHODS), default="hierarchical")
p.add_argument("--csv", required=True, help="contacts: vertex_object,vertex_id,tet_object,tet_id")
p.add_argument("--json", required=True)
a = p.parse_args()

hss_paraview.load_plugin()
readers = hss_paraview.open_meshes(hss_paraview.scene_files(a.manifest, a.scene))
cd = simple.HSSCollisionDetection(Input=readers)
cd.Method = METHODS[a.method]
cd.UpdatePipeline()
total = cd.GetDataInformation().GetNumberOfPoints()  # summed over ranks
tuples = hss_paraview.contact_tuples(cd)


def leaves(data):
    """The leaf datasets of a (nested) multiblock, depth first, in order."""
    if data.IsA("vtkMultiBlockDataSet"):
        out = []
        for i in range(data.GetNumberOfBlocks()):
            out.extend(leaves(data.GetBlock(i)))
        return out
    return [data]


# Output 1, gathered from every rank: each object must come once (from rank
# 0; the other ranks give empty meshes), its Colliding / CollidingTet flags
# those of all ranks' contacts (the contact's vertex, its tet and the tet's
# four points).
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from paraview import servermanager  # noqa: E402

objs = leaves(servermanager.Fetch(cd, idx=1))
copies = [0] * len(readers)
meshes = [None] * len(readers)
for k, leaf in enumerate(objs):
    if leaf is not None and leaf.GetNumberOfPoints() > 0:
        copies[k % len(readers)] += 1
        meshes[k % len(readers)] = leaf
flags_match = all(c == 1 for c in copies)
colliding_points = 0
if flags_match:
    want_p = [[0] * m.GetNumberOfPoints() for m in meshes]
    want_c = [[0] * m.GetNumberOfCells() for m in meshes]
    for vo, vid, to, tid in tuples:
        want_p[vo][vid] = 1
        want_c[to][tid] = 1
        ids = meshes[to].GetCell(tid).GetPointIds()
        for j in range(ids.GetNumberOfIds()):
            want_p[to][ids.GetId(j)] = 1
    for i, m in enumerate(meshes):
        got_p = vtk_to_numpy(m.GetPointData().GetArray("Colliding")).tolist()
        got_c = vtk_to_numpy(m.GetCellData().GetArray("CollidingTet")).tolist()
        flags_match = flags_match and got_p == want_p[i] and got_c == want_c[i]
        colliding_points += sum(got_p)

with open(a.csv, "w") as f:
    f.write("vertex_object,vertex_id,tet_object,tet_id\n")
    for t in tuples:
        f.write("%d,%d,%d,%d\n" % t)
summary = {
    "scene": a.scene,
    "objects": len(readers),
    "ranks": hss_paraview.number_of_ranks(),
    "method": a.method,
    "contacts": total,
    "gathered": len(tuples),
    "distinct": len(set(tuples)),
    "object_copies": copies,
    "flags_match": flags_match,
    "colliding_points": colliding_points,
    # this process's (rank 0's) share: below "contacts" when the work is split
    "rank0_contacts": cd.GetClientSideObject().GetOutputDataObject(0).GetNumberOfPoints(),
}
with open(a.json, "w") as f:
    json.dump(summary, f, indent=2)
print(json.dumps(summary))
