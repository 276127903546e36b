"""Driver of the ParaView plugin tests and benchmark (Debian's /usr/bin/python3;
ParaView programs run in their own processes through scripts/paraview-plugin.sh,
so VTK 9.1 and ParaView's VTK never meet in one process).

  hss_pv_test.py collide    --ranks N --scene S ...  pvbatch's contacts == hss collide's
  hss_pv_test.py screenshot --baseline PNG ...       example script's image == baseline
  hss_pv_test.py bench      --out JSON ...           1 vs 2 ranks, speed-up
  hss_pv_test.py proxies    ...                       the plugin's proxies and their properties
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.abspath(os.path.join(HERE, "..", ".."))
PLUGIN_SH = os.path.join(SRC, "scripts", "paraview-plugin.sh")
PV_DIR = os.path.join(SRC, "Filters", "ParaView")


def fail(msg):
    print("hss_pv_test: FAILED: " + msg)
    sys.exit(1)


def run(cmd, **kw):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    sys.stdout.write(r.stdout)
    if r.returncode != 0:
        fail("%s exited with %d" % (" ".join(cmd), r.returncode))
    return r.stdout


def mpi_env():
    env = dict(os.environ)
    # Containers often forbid the cross-memory attach of OpenMPI's shared-memory
    # transport; its warning would otherwise end up in the test output.
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    env.setdefault("OMPI_MCA_rmaps_base_oversubscribe", "1")
    # Waiting ranks yield the core instead of spinning (the machine is shared).
    env.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")
    return env


def pv_run(a, ranks, script, *args):
    cmd = [PLUGIN_SH, "--dir", a.plugin_dir, "run", "--",
           "mpirun", "--allow-run-as-root", "-np", str(ranks), "pvbatch", script] + list(args)
    return run(cmd, env=mpi_env())


def scene_files(manifest, scene):
    with open(manifest) as f:
        m = json.load(f)
    base = os.path.dirname(os.path.abspath(manifest))
    return [os.path.join(base, m["meshes"][n]["file"]) for n in m["scenes"][scene]]


def read_tuples(path):
    with open(path) as f:
        return sorted(tuple(int(x) for x in row[:4]) for row in list(csv.reader(f))[1:])


def cmd_collide(a):
    os.makedirs(a.work, exist_ok=True)
    tag = "%s_np%d" % (a.scene, a.ranks)
    ref_csv = os.path.join(a.work, "%s_hss.csv" % a.scene)
    out = run([a.hss, "collide", "--csv", ref_csv] + scene_files(a.manifest, a.scene))
    ref = json.loads(out.strip().splitlines()[-1])
    pv_csv = os.path.join(a.work, tag + ".csv")
    pv_json = os.path.join(a.work, tag + ".json")
    pv_run(a, a.ranks, os.path.join(PV_DIR, "Testing", "hss_pv_collide.py"),
           "--manifest", a.manifest, "--scene", a.scene, "--csv", pv_csv, "--json", pv_json)
    with open(pv_json) as f:
        got = json.load(f)
    if got["ranks"] != a.ranks:
        fail("pvbatch ran on %d ranks, not %d" % (got["ranks"], a.ranks))
    if ref["contacts"] <= 0:
        fail("scene %s has no contacts: the comparison would prove nothing" % a.scene)
    if got["contacts"] != ref["contacts"]:
        fail("pvbatch on %d ranks found %d contacts, hss collide %d"
             % (a.ranks, got["contacts"], ref["contacts"]))
    if got["gathered"] != got["contacts"] or got["distinct"] != got["contacts"]:
        fail("contacts counted twice or lost between ranks: %s" % got)
    if read_tuples(pv_csv) != read_tuples(ref_csv):
        fail("the (vertex, tet) pairs differ from hss collide's")
    # Output 1: every object once over all ranks, flagged by all contacts.
    if got["object_copies"] != [1] * got["objects"]:
        fail("output 1 holds the objects %s times over the ranks, not once each"
             % got["object_copies"])
    if not got["flags_match"] or got["colliding_points"] <= 0:
        fail("output 1's Colliding / CollidingTet flags are not those of the contacts "
             "of all ranks (%d colliding points)" % got["colliding_points"])
    # The filter splits the vertices into x slabs, one per rank: on scene B
    # (a 10 x 10 layout) every rank finds contacts; on scene A the contacts
    # may all lie in one slab, so only B checks that the work was shared.
    if a.ranks > 1 and a.scene == "B" and not 0 < got["rank0_contacts"] < got["contacts"]:
        fail("rank 0 found %d of %d contacts: the vertices were not split between ranks"
             % (got["rank0_contacts"], got["contacts"]))
    print("scene %s, %d ranks: %d contacts, the same pairs as hss collide (rank 0: %d); "
          "output 1: each object once, %d colliding points, flags as the contacts'"
          % (a.scene, a.ranks, got["contacts"], got["rank0_contacts"], got["colliding_points"]))


def cmd_screenshot(a):
    from vtkmodules.vtkImagingCore import vtkImageDifference
    from vtkmodules.vtkIOImage import vtkPNGReader, vtkPNGWriter

    if not a.baseline or not os.path.isfile(a.baseline):
        fail("baseline image %s does not exist" % a.baseline)
    os.makedirs(a.work, exist_ok=True)
    png = os.path.join(a.work, "hss_collide_%s.png" % a.scene)
    if os.path.exists(png):
        os.remove(png)
    pv_run(a, 1, os.path.join(PV_DIR, "Examples", "hss_collide.py"), a.manifest,
           "--scene", a.scene, "--png", png, "--size", "400", "300")
    if not os.path.exists(png):
        fail("the example wrote no screenshot")
    readers = []
    for f in (png, a.baseline):
        r = vtkPNGReader()
        r.SetFileName(f)
        r.Update()
        readers.append(r)
    if readers[0].GetOutput().GetDimensions() != readers[1].GetOutput().GetDimensions():
        fail("screenshot size %s differs from the baseline's %s"
             % (readers[0].GetOutput().GetDimensions(), readers[1].GetOutput().GetDimensions()))
    d = vtkImageDifference()
    d.SetInputConnection(readers[0].GetOutputPort())
    d.SetImageConnection(readers[1].GetOutputPort())
    d.Update()
    err = d.GetThresholdedError()
    print("screenshot vs baseline: thresholded error %.3f (limit %.3f)" % (err, a.threshold))
    if err > a.threshold:
        w = vtkPNGWriter()
        w.SetFileName(os.path.join(a.work, "hss_collide_%s.diff.png" % a.scene))
        w.SetInputConnection(d.GetOutputPort())
        w.Write()
        fail("screenshot %s differs from %s" % (png, a.baseline))


def cmd_bench(a):
    os.makedirs(a.work, exist_ok=True)
    cases = []
    for scene_args, label in ((["--scene", a.scene], "scene"),
                              (["--copies", str(a.copies), "--copies-of", a.copies_of], "copies")):
        runs = {}
        for ranks in (1, 2):
            out = os.path.join(a.work, "bench_%s_np%d.json" % (label, ranks))
            pv_run(a, ranks, os.path.join(PV_DIR, "Testing", "hss_pv_bench.py"),
                   "--manifest", a.manifest, "--repeat", str(a.repeat), "--json", out, *scene_args)
            with open(out) as f:
                runs[ranks] = json.load(f)
        if runs[1]["contacts"] != runs[2]["contacts"]:
            fail("%s: %d contacts on 1 rank, %d on 2" % (label, runs[1]["contacts"], runs[2]["contacts"]))
        cases.append({
            "scene": runs[1]["scene"],
            "objects": runs[1]["objects"],
            "points": runs[1]["points"],
            "tets": runs[1]["tets"],
            "contacts": runs[1]["contacts"],
            "ms_1rank": runs[1]["median_ms"],
            "ms_2ranks": runs[2]["median_ms"],
            "speedup_2ranks": runs[1]["median_ms"] / runs[2]["median_ms"],
            # rank 0's own detection time (hash build of every object + its share of queries)
            "rank0_detect_ms_1rank": statistics.median(runs[1]["rank0_detect_ms"]),
            "rank0_detect_ms_2ranks": statistics.median(runs[2]["rank0_detect_ms"]),
            "rank0_phases_ms_1rank": runs[1]["rank0_phases_ms"],
            "rank0_phases_ms_2ranks": runs[2]["rank0_phases_ms"],
            "runs": runs,
        })
    result = {"benchmark": "paraview_mpi_collision", "threads_per_rank": 1,
              "load_average": os.getloadavg(),
              "repeat": a.repeat, "cores": os.cpu_count(), "cases": cases}
    with open(a.out, "w") as f:
        json.dump(result, f, indent=2)
    print(json.dumps({c["scene"]: {k: c[k] for k in ("tets", "contacts", "ms_1rank", "ms_2ranks",
                                                    "speedup_2ranks")} for c in cases}, indent=2))


# Proxies of the loaded plugin and properties each must have.
PROXIES = {
    "HSSINRReader": ["FileName"],
    "HSSLabelSurface": ["Input", "Label"],
    "HSSTetGenMesher": ["Input", "RadiusEdgeRatio"],
    "HSSCollisionDetection": ["Input", "Method", "NumberOfContacts"],
    "HSSTissueCut": ["Input", "Blade", "Mode", "SnapFraction", "MinDihedralDeg", "RemoveFragments"],
    "HSSTissueModel": ["Input", "Density", "DistanceStiffness", "VolumeStiffness",
                       "AreaStiffness", "Damping", "Integrator", "Iterations", "TimeStep",
                       "NumberOfSteps"],
    "HSSCollisionResponse": ["Input", "Tool", "Contacts", "Deformation", "Feedback", "Integrator",
                             "TissueStiffness", "ForceThreshold", "TimeStep", "NumberOfSteps",
                             "Reset", "SceneFile", "Parameters", "FeedbackForce", "DeviceForce",
                             "NumberOfContacts", "SimulationTime"],
}

PROXIES_SCRIPT = """import json, sys
sys.path.insert(0, %r)
import hss_paraview
from paraview import servermanager as sm
hss_paraview.load_plugin()
found = {}
for group in ("sources", "filters"):
    for name in %r:
        proto = sm.ProxyManager().SMProxyManager.GetPrototypeProxy(group, name)
        if proto is not None:
            found[name] = sorted(sm._getPyProxy(proto).ListProperties())
print("HSS_PROXIES " + json.dumps(found))
"""


def cmd_proxies(a):
    os.makedirs(a.work, exist_ok=True)
    script = os.path.join(a.work, "hss_pv_proxies.py")
    with open(script, "w") as f:
        f.write(PROXIES_SCRIPT % (os.path.join(PV_DIR, "Python"), sorted(PROXIES)))
    out = run([PLUGIN_SH, "--dir", a.plugin_dir, "run", "--", "pvbatch", script])
    lines = [l for l in out.splitlines() if l.startswith("HSS_PROXIES ")]
    if not lines:
        fail("pvbatch printed no proxy list")
    found = json.loads(lines[-1][len("HSS_PROXIES "):])
    for name, props in sorted(PROXIES.items()):
        if name not in found:
            fail("the plugin has no proxy %s" % name)
        missing = sorted(set(props) - set(found[name]))
        if missing:
            fail("%s lacks the properties %s" % (name, ", ".join(missing)))
        print("%s: %d properties" % (name, len(found[name])))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("command", choices=["collide", "screenshot", "bench", "proxies"])
    p.add_argument("--plugin-dir", required=True, help="DIR of scripts/paraview-plugin.sh build DIR")
    p.add_argument("--manifest", required=True)
    p.add_argument("--work", required=True, help="folder for outputs")
    p.add_argument("--hss", help="the hss program (collide)")
    p.add_argument("--scene", default="B")
    p.add_argument("--ranks", type=int, default=1)
    p.add_argument("--baseline")
    p.add_argument("--threshold", type=float, default=10.0)
    p.add_argument("--copies", type=int, default=0,
                   help="bench: copies of --copies-of (0: ten times the largest scene's tets)")
    p.add_argument("--copies-of", default="kidney")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--out")
    a = p.parse_args()
    if a.command == "collide":
        cmd_collide(a)
    elif a.command == "screenshot":
        cmd_screenshot(a)
    elif a.command == "proxies":
        cmd_proxies(a)
    else:
        cmd_bench(a)


main()
