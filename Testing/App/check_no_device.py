"""A scene without a device (device=none): the app runs without a haptic
thread, says so, and the force log holds only zero forces."""
import csv
import subprocess
import sys

app, data, log = sys.argv[1], sys.argv[2], sys.argv[3]
p = subprocess.run([app, "--headless", "--data", data, "--set", "device=none", "--frames", "30",
                    "--force-log", log], capture_output=True, text=True)
print(p.stdout, p.stderr)
if p.returncode != 0:
    sys.exit("FAILED: hss-app exited %d" % p.returncode)
if "no haptic thread" not in p.stdout + p.stderr:
    sys.exit("FAILED: the app does not say that it runs without a haptic thread")
rows = list(csv.DictReader(open(log)))
if not rows:
    sys.exit("FAILED: empty force log")
nonzero = [r for r in rows if any(float(r[k]) != 0.0 for k in ("fx", "fy", "fz"))]
if nonzero:
    sys.exit("FAILED: %d of %d rows have a force without a device" % (len(nonzero), len(rows)))
print("%d rows, all zero force" % len(rows))
