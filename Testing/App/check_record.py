#!/usr/bin/env python3
"""hss-app --record: the window on the palpation scene (its probe through the
port) writes the session as a script; the file has the documented 6-DOF
header and one row per frame with time increasing, and the headless app
replays it (the same reader as --script).

usage: check_record.py HSS_APP DATA_DIR SCENE WORK_DIR"""
import os
import subprocess
import sys

app, data, scene, work = sys.argv[1:5]
os.makedirs(work, exist_ok=True)
record = os.path.join(work, "session.csv")
run = subprocess.run([app, "--no-hardware", "--data", data, "--scene", scene, "--quit-after", "20",
                      "--record", record], capture_output=True, text=True, timeout=240)
print(run.stdout[-800:], run.stderr[-800:])
if run.returncode != 0 or "window ran 20 frames" not in run.stdout:
    sys.exit("the window did not run 20 frames")
lines = open(record).read().splitlines()
if lines[0] != "t,x,y,z,qw,qx,qy,qz,jaw,instrument":
    sys.exit("header: " + lines[0])
rows = [l.split(",") for l in lines[1:] if l]
times = [float(r[0]) for r in rows]
if len(rows) < 19 or any(b <= a for a, b in zip(times, times[1:])) or any(len(r) != 10 for r in rows):
    sys.exit("%d rows, times %s" % (len(rows), times[:5]))
if any(r[9] != "probe" for r in rows):
    sys.exit("the palpation scene's instrument is the probe")
replay = subprocess.run([app, "--headless", "--data", data, "--scene", scene, "--script", record],
                        capture_output=True, text=True, timeout=240)
print(replay.stdout[-600:], replay.stderr[-600:])
if replay.returncode != 0:
    sys.exit("the headless app refused the recorded session")
print("ok: %d rows over %.2f s, replayed" % (len(rows), times[-1]))
