#!/usr/bin/env python3
"""The scripted excision half-way through its incision, headless: hss-app on
Data/scenes/excision.json with Data/scenes/excision-demo.csv up to T = 12 s
(half the incision by the tets the cutter splits), from
the default camera raised 40 degrees about its focal point, the organs'
outer surfaces see-through (--tissue-opacity 0.3) so that the incision
under the tumour shows; its cut faces are drawn opaque as cut tissue.

Checked without the app: the scalpel's edge positions up to T (the script's
tips through the port plus the scene's blade, every row) that lie inside the
kidney as loaded are where the cut faces are; projected into the image with
the camera the app reports (--stats-json "view"), at least 35 % of them must
have cut-tissue pixels (red 2.4 times green and blue and brighter than 80:
the kidney seen through is under twice) within 4 px (51 % when this test
was written: the cutter splits a tet once the edge has swept through it,
so the last strips show few faces yet), and at least 90 % of the cut-tissue
pixels must lie within 12 px of the projected path (nothing else is
coloured as cut; 100 % of 28434 when written). The image is then compared with BASELINE.png when given.

usage: check_excision_halfway.py HSS_APP DATA_DIR SOURCE_DIR WORK_DIR [BASELINE.png]"""
import json
import os
import subprocess
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from laparoscopy_checks import Camera, Checks, script_tips  # noqa: E402

app, data, source, work = sys.argv[1:5]
baseline = sys.argv[5] if len(sys.argv) > 5 else None
os.makedirs(work, exist_ok=True)
scene_path = os.path.join(source, "Data/scenes/excision.json")
script_path = os.path.join(source, "Data/scenes/excision-demo.csv")
scene = json.load(open(scene_path))
# s: half of the incision by the cutter's count: `hss cut` of the same edge
# path on the kidney splits 238 tets up to 12 s, 483 up to 17.85 s (the
# scalpel's last row; 111 up to 9 s, half the scalpel's time)
T = 12.0
W, H = 800, 600
check = Checks()


shot = os.path.join(work, "excision-halfway.png")
stats = os.path.join(work, "excision-halfway.json")
run = subprocess.run([app, "--headless", "--scene", scene_path, "--data", data, "--script",
                      script_path, "--frames", str(int(round(T * 30))), "--render-hz", "5",
                      "--camera-orbit", "0,40", "--tissue-opacity", "0.3", "--size",
                      "%dx%d" % (W, H), "--screenshot", shot, "--stats-json", stats] +
                     (["--compare", baseline] if baseline else []), capture_output=True, text=True)
print(run.stdout[-800:])
if run.returncode not in (0, 2) or not os.path.exists(shot):
    print(run.stderr)
    sys.exit("hss-app failed (%d)" % run.returncode)
check(run.returncode == 0, "the half-way frame matches its baseline" if baseline else "hss-app ran")
camera = Camera(json.load(open(stats))["view"], W, H)

# The edge's positions while the scalpel cut, up to T, inside the kidney.
blade = np.array(scene["cut"]["blade"], float).reshape(2, 3)
edge = [tip + blade[0] + s * (blade[1] - blade[0])
        for t, tip, kind in script_tips(scene, script_path) if kind == "scalpel" and t <= T
        for s in np.linspace(0, 1, 5)]
reader = vtk.vtkXMLUnstructuredGridReader()
reader.SetFileName(os.path.join(data, scene["meshes"]["organs"][0] + ".vtu"))
reader.Update()
locator = vtk.vtkCellLocator()
locator.SetDataSet(reader.GetOutput())
locator.BuildLocator()
cell, pc, w = vtk.vtkGenericCell(), [0.0] * 3, [0.0] * 8
inside = [p for p in edge if locator.FindCell(list(p), 0.0, cell, pc, w) >= 0]
path = np.array([camera.project(p)[:2] for p in inside])
print("edge positions up to %.1f s: %d, inside the kidney: %d" % (T, len(edge), len(inside)))
check(len(inside) >= 50, "the edge cut inside the kidney (%d positions)" % len(inside))

r = vtk.vtkPNGReader()
r.SetFileName(shot)
r.Update()
img = r.GetOutput()
nx, ny, _ = img.GetDimensions()
rgb = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(ny, nx, -1)[:, :, :3].astype(float)
red, green, blue = rgb[..., 0], rgb[..., 1], rgb[..., 2]
cut = (red > 2.4 * green) & (red > 2.4 * blue) & (red > 80)
rows, cols = np.nonzero(cut)  # rows bottom-up, as VTK stores the image
print("cut-tissue pixels: %d" % len(rows))
check(len(rows) >= 500, "the incision shows: %d cut-tissue pixels" % len(rows))
if len(rows) and len(path):
    near = [cut[max(0, int(y) - 4):int(y) + 5, max(0, int(x) - 4):int(x) + 5].any()
            for x, y in path if 0 <= x < nx and 0 <= y < ny]
    share = float(np.mean(near)) if near else 0.0
    check(share >= 0.35, "%.0f %% of the edge's projected path has cut tissue within 4 px" %
          (100 * share))
    pixels = np.stack([cols + 0.5, rows + 0.5], axis=1)
    step = max(1, len(pixels) // 4000)
    d = np.min(np.linalg.norm(pixels[::step, None, :] - path[None, :, :], axis=2), axis=1)
    check(float(np.mean(d <= 12)) >= 0.9,
          "%.0f %% of the cut-tissue pixels lie within 12 px of the path" %
          (100 * float(np.mean(d <= 12))))
check.exit()
