"""hss bench collision --quick: the JSON holds every scene and method, the
exact methods show 0 missed and 0 extra against brute force, surface-only
shows what it misses, and the tool-against-kidney step is measured. Speed
targets are reported by the benchmark itself, not asserted here (the
machine is shared)."""
import argparse
import json
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hss", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    p = subprocess.run([a.hss, "bench", "collision", "--quick", "--data", a.data, "--json", a.out],
                       capture_output=True, text=True)
    print(p.stdout)
    if p.returncode != 0:
        print("FAILED:", p.stderr)
        return 1
    r = json.load(open(a.out))
    failures = 0
    scenes = {t["scene"] for t in r["table1"]}
    if scenes != {"A", "B", "C", "D", "mixed"}:
        print("FAILED: scenes", scenes)
        failures += 1
    for run in r["runs"]:
        exact = run["method"] in ("hierarchical", "uniform", "brute") and run["setting"] != "surface-only"
        if exact and (run["missed"] or run["extra"]):
            print("FAILED: exact method not exact:", run)
            failures += 1
        if run["median_ms"] <= 0:
            print("FAILED: no time:", run)
            failures += 1
    methods = {(x["method"], x["threads"]) for x in r["runs"]}
    for m in ("hierarchical", "uniform", "vtkStaticCellLocator"):
        for t in ("1", "all"):
            if (m, t) not in methods:
                print("FAILED: missing", m, t)
                failures += 1
    # The scene built for very different tet sizes has them, and every
    # target is reported with a verdict that agrees with its numbers.
    mixed = [t for t in r["table1"] if t["scene"] == "mixed"]
    if mixed:
        p5, p50, p95 = mixed[0]["tet_side_p5_p50_p95_m"]
        if not (p95 > 5 * p5 and mixed[0]["hierarchy_levels"] >= 4):
            print("FAILED: scene mixed has no very different tet sizes:", p5, p95, mixed[0]["hierarchy_levels"])
            failures += 1
    # Hierarchical against the best uniform size of the sweep, head to head:
    # that size is the fastest uniform row of the sweep, and the ratio is of
    # the head-to-head times.
    for t in r["table1"]:
        for th, thr in (("single_thread", "1"), ("all_threads", "all")):
            x = t[th]
            unif = [u for u in r["runs"] if u["scene"] == t["scene"] and u["threads"] == thr
                    and u["method"] == "uniform"]
            fastest = min(unif, key=lambda u: u["median_ms"]) if unif else None
            want = "cell %sx avg edge" % ("%g" % x.get("head_to_head_best_uniform_factor", -1))
            h, u = x.get("head_to_head_hierarchical_ms", 0), x.get("head_to_head_best_uniform_ms", 0)
            if (fastest is None or fastest["setting"] != want or h <= 0 or u <= 0
                    or abs(x["hierarchical_over_best_uniform"] - h / u) > 1e-9
                    or abs(x["hierarchical_over_best_uniform_in_sweep"]
                           - x["hierarchical_ms"] / x["best_uniform_ms"]) > 1e-9):
                print("FAILED: head to head of scene", t["scene"], th, x, "fastest uniform", fastest)
                failures += 1
    names = [t["target"] for t in r.get("targets", [])]
    for want in ("scene A hierarchical ms (1 thread)", "scene mixed hierarchical / uniform at its default size (1 thread)",
                 "scene A hierarchical / best uniform, head to head (all threads)",
                 "tool vs unchanged kidney us (1 thread)", "exact methods: contacts missed + extra"):
        if want not in names:
            print("FAILED: no target", want)
            failures += 1
    for t in r.get("targets", []):
        met = t["value"] <= t["limit"] if t["relation"] == "<=" else t["value"] >= t["limit"]
        if met != t["met"]:
            print("FAILED: verdict disagrees with its numbers:", t)
            failures += 1
        if t["target"].startswith("exact") and not t["met"]:
            print("FAILED: an exact method missed or added contacts")
            failures += 1
    if "tool_vs_kidney" not in r or r["tool_vs_kidney"]["median_us"] <= 0:
        print("FAILED: no tool-vs-kidney figure")
        failures += 1
    else:
        tool = r["tool_vs_kidney"]
        if tool["kidney_hash_builds"] > 2:
            print("FAILED: the unchanged kidney was re-hashed", tool["kidney_hash_builds"], "times")
            failures += 1
        # One sweep after each scene; the figure is the median of theirs.
        sweeps = sorted(tool["sweep_median_us"])
        middle = (sweeps[(len(sweeps) - 1) // 2] + sweeps[len(sweeps) // 2]) / 2 if sweeps else -1
        if tool["sweeps"] != len(scenes) or len(sweeps) != tool["sweeps"] or abs(middle - tool["median_us"]) > 1e-9:
            print("FAILED: tool sweeps", tool["sweeps"], sweeps, "median", tool["median_us"], "for", len(scenes), "scenes")
            failures += 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
