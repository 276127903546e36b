"""hss collide on every Data scene: hierarchical and uniform give exactly the
brute-force contacts (CSV rows identical), on one thread and on all; the
dense scenes too (the rotated 16^3 cubes, the pile of kidneys, the liver's
self-collision; the 24^3 cubes are left to the benchmark for time); bad
input fails with a message naming the problem."""
import argparse
import json
import os
import subprocess
import sys


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hss", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    manifest = json.load(open(os.path.join(a.data, "manifest.json")))
    failures = 0
    for scene in ("D", "C", "B", "A", "mixed", "training", "cubes16", "pile", "liver_self"):
        names = manifest["scenes"].get(scene)
        if not names:
            print(f"FAILED: manifest has no scene {scene}")
            failures += 1
            continue
        files = [os.path.join(a.data, manifest["meshes"][n]["file"]) for n in names]
        self_flag = ["--self"] if scene.endswith("_self") else []
        results = {}
        for method in ("brute", "hierarchical", "uniform"):
            for threads in ("1", "all"):
                if method == "brute" and threads == "1" and scene in ("A", "mixed", "cubes16", "pile", "liver_self"):
                    continue  # the reference once is enough on the big scene
                csv = os.path.join(a.work, f"{scene}-{method}-{threads}.csv")
                rc, out, err = run([a.hss, "collide", "--method", method, "--threads", threads,
                                    "--csv", csv] + self_flag + files)
                if rc != 0:
                    print(f"FAILED: {scene} {method}: exit {rc}: {err}")
                    failures += 1
                    continue
                j = json.loads(out)
                rows = open(csv).read().splitlines()
                assert rows[0].startswith("vertex_object,vertex_id,tet_object,tet_id"), rows[0]
                keys = [tuple(int(x) for x in r.split(",")[:4]) for r in rows[1:]]
                if keys != sorted(keys) or len(set(keys)) != len(keys):
                    print(f"FAILED: {scene} {method}: rows not sorted or duplicated")
                    failures += 1
                if j["contacts"] != len(keys):
                    print(f"FAILED: {scene} {method}: JSON count {j['contacts']} != {len(keys)} rows")
                    failures += 1
                results[(method, threads)] = keys
        ref = results.get(("brute", "all"))
        if ref is None:
            continue
        if scene == "cubes16" and len(ref) != 3836:
            # The count issue 20 reports for this scene (measured there with
            # other detectors on the same definition of the two cubes).
            print(f"FAILED: cubes16 has {len(ref)} contacts, issue 20 reports 3836")
            failures += 1
        if scene in ("A", "B", "C", "D", "mixed", "cubes16", "pile") and not ref:
            print(f"FAILED: scene {scene} has no contacts: its objects must overlap")
            failures += 1
        for k, keys in results.items():
            if keys != ref:
                missed = len(set(ref) - set(keys))
                extra = len(set(keys) - set(ref))
                print(f"FAILED: {scene} {k}: {missed} missed, {extra} extra against brute force")
                failures += 1
        print(f"scene {scene}: {len(ref)} contacts, all methods agree" if not failures else "")
    # Repeat timing gives a median; bad input gives a clear error.
    d = [os.path.join(a.data, manifest["meshes"][n]["file"]) for n in manifest["scenes"]["D"]]
    rc, out, err = run([a.hss, "collide", "--repeat", "5"] + d)
    j = json.loads(out)
    if rc != 0 or not (j.get("median_ms", -1) > 0) or j.get("repeat") != 5:
        print("FAILED: --repeat gives no median")
        failures += 1
    rc, out, err = run([a.hss, "collide", "--method", "octree"] + d)
    if rc == 0 or "octree" not in err:
        print("FAILED: unknown method is not named in the error")
        failures += 1
    rc, out, err = run([a.hss, "collide", os.path.join(a.work, "missing.vtu")])
    if rc == 0 or "missing.vtu" not in err:
        print("FAILED: a missing file is not named in the error")
        failures += 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
