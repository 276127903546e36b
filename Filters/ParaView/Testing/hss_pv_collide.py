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
    # this process's (rank 0's) share: below "contacts" when the work is split
    "rank0_contacts": cd.GetClientSideObject().GetOutputDataObject(0).GetNumberOfPoints(),
}
with open(a.json, "w") as f:
    json.dump(summary, f, indent=2)
print(json.dumps(summary))
