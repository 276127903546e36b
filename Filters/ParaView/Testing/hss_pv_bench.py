"""pvbatch benchmark of HSSCollisionDetection on any number of MPI ranks (one
thread each): a scene of `hss data`, or many overlapping copies of one mesh
(by default the kidney). Writes the median wall time of fresh detections
(inputs already read) as JSON.

  scripts/paraview-plugin.sh run -- mpirun -np N pvbatch hss_pv_bench.py \
      --manifest DATA/manifest.json (--scene S|largest | --copies K [--copies-of kidney]) --json OUT
"""
import argparse
import json
import math
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import hss_paraview  # noqa: E402
from paraview import simple  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument("--manifest", required=True)
p.add_argument("--scene", help="a scene, or 'largest' (most tets)")
p.add_argument("--copies", type=int, help="copies of --copies-of; 0: ten times the largest scene's tets")
p.add_argument("--copies-of", default="kidney")
p.add_argument("--repeat", type=int, default=3)
p.add_argument("--json", required=True)
a = p.parse_args()
if (a.scene is None) == (a.copies is None):
    sys.exit("give --scene or --copies")

with open(a.manifest) as f:
    manifest = json.load(f)
meshes = manifest["meshes"]


def scene_tets(s):
    return sum(meshes[n]["tets"] for n in manifest["scenes"][s])


largest = max(manifest["scenes"], key=scene_tets)
hss_paraview.load_plugin()

if a.scene is not None:
    scene = largest if a.scene == "largest" else a.scene
    inputs = hss_paraview.open_meshes(hss_paraview.scene_files(a.manifest, scene))
    names = manifest["scenes"][scene]
    label = scene
else:
    if a.copies_of not in meshes:
        sys.exit("mesh %r is not in %s" % (a.copies_of, a.manifest))
    m = meshes[a.copies_of]
    copies = a.copies or math.ceil(10 * scene_tets(largest) / m["tets"])
    base = hss_paraview.open_meshes(
        [os.path.join(os.path.dirname(os.path.abspath(a.manifest)), m["file"])])[0]
    base.UpdatePipeline()
    b = base.GetDataInformation().GetBounds()
    size = [b[1] - b[0], b[3] - b[2], b[5] - b[4]]
    # Copies on a grid whose pitch is 80 % of the mesh's extent on each axis,
    # so that neighbours overlap.
    k = math.ceil(copies ** (1.0 / 3.0))
    inputs = []
    for i in range(copies):
        t = simple.Transform(Input=base)
        t.Transform = "Transform"
        t.Transform.Translate = [0.8 * size[0] * (i % k), 0.8 * size[1] * ((i // k) % k),
                                 0.8 * size[2] * (i // (k * k))]
        inputs.append(t)
    names = [a.copies_of] * copies
    label = "%s_x%d" % (a.copies_of, copies)

points = sum(meshes[n]["points"] for n in names)
tets = sum(meshes[n]["tets"] for n in names)


def detect():
    cd = simple.HSSCollisionDetection(Input=inputs)
    cd.Threaded = 0
    t0 = time.perf_counter()
    cd.UpdatePipeline()
    n = cd.GetDataInformation().GetNumberOfPoints()  # waits for every rank
    ms = 1000.0 * (time.perf_counter() - t0)
    fd = cd.GetClientSideObject().GetOutputDataObject(0).GetFieldData()
    # rank 0's own detection and its phases
    filter_ms.append(fd.GetArray("TotalMs").GetValue(0))
    for ph in phases:
        phases[ph].append(fd.GetArray(ph).GetValue(0))
    simple.Delete(cd)
    return n, ms


filter_ms = []
phases = {"BuildMs": [], "QueryMs": [], "NarrowMs": []}

contacts, first_ms = detect()  # also reads every input on every rank
times = []
for _ in range(a.repeat):
    n, ms = detect()
    if n != contacts:
        sys.exit("contacts changed between runs: %d, then %d" % (contacts, n))
    times.append(ms)
result = {
    "scene": label,
    "ranks": hss_paraview.number_of_ranks(),
    "threads_per_rank": 1,
    "objects": len(inputs),
    "points": points,
    "tets": tets,
    "contacts": contacts,
    "first_ms": first_ms,
    "times_ms": times,
    "median_ms": statistics.median(times),
    "rank0_detect_ms": filter_ms[1:],
    "rank0_phases_ms": {ph: statistics.median(v[1:]) for ph, v in phases.items()},
}
with open(a.json, "w") as f:
    json.dump(result, f, indent=2)
print(json.dumps({k: result[k] for k in ("scene", "ranks", "tets", "contacts", "median_ms",
                                    "rank0_detect_ms")}))
