#!/usr/bin/env python3
"""Depth cue: the instrument's shadow on the tissue (hss-app --shadows on).

Renders palpation.json's scope view headless at the start (the probe above
the tumour, nothing touching) with and without shadows; the two renders
have the same lights and differ only in the shadow-map pass. From the
camera and the shadow light the app reports (--stats-json "view"), this
script finds, without the app, where the probe's shadow must fall on the
tissue (the kidney and tumour surfaces of the data directory, at rest):
for every second pixel around the probe's image, the tissue point the
camera's ray through it meets (pixels showing the probe or its shaft left
out) is in the probe's shadow when the segment from the light to it passes
within 0.8 probe radii of the probe's centre, and lit when it passes 1.5 to
3 radii from it and clear of the shaft. Over the shadowed pixels the render
with shadows must be darker than the one without (mean luminance below
85 %); over the lit ones the two must agree (within 3 %).

usage: check_shadows.py HSS_APP DATA_DIR SCENE.json WORK_DIR"""
import json
import os
import subprocess
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from laparoscopy_checks import Camera, Checks  # noqa: E402

app, data, scene_path, work = sys.argv[1:5]
os.makedirs(work, exist_ok=True)
scene = json.load(open(scene_path))
W, H = 640, 480
check = Checks()


def render(shadows):
    shot = os.path.join(work, "shadows-%s.png" % shadows)
    stats = os.path.join(work, "shadows-%s.json" % shadows)
    run = subprocess.run([app, "--headless", "--scene", scene_path, "--data", data, "--frames", "1",
                          "--size", "%dx%d" % (W, H), "--shadows", shadows, "--screenshot", shot,
                          "--stats-json", stats], capture_output=True, text=True)
    if run.returncode != 0:
        print(run.stdout, run.stderr)
        sys.exit("hss-app failed (%d)" % run.returncode)
    r = vtk.vtkPNGReader()
    r.SetFileName(shot)
    r.Update()
    img = r.GetOutput()
    nx, ny, _ = img.GetDimensions()
    rgb = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(ny, nx, -1)[:, :, :3]
    # rows bottom-up as VTK stores them: row index = window y
    return rgb.astype(float) @ np.array([0.2126, 0.7152, 0.0722]), json.load(open(stats))["view"]


lum_off, view_off = render("off")
lum_on, view = render("on")
check(view["shadows"] is True and view_off["shadows"] is False, "the app reports shadows on / off")
check(view["camera_position"] == view_off["camera_position"], "the same camera in both renders")

# The tissue at rest: the scene's organ meshes' boundaries.
surfaces = vtk.vtkAppendPolyData()
for name in scene["meshes"]["organs"]:
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(data, name + ".vtu"))
    r.Update()
    s = vtk.vtkDataSetSurfaceFilter()
    s.SetInputData(r.GetOutput())
    s.Update()
    surfaces.AddInputData(s.GetOutput())
surfaces.Update()
tree = vtk.vtkStaticCellLocator()
tree.SetDataSet(surfaces.GetOutput())
tree.BuildLocator()


def first_hit(a, b):
    """The tissue point nearest to a on the segment a-b (None: no hit)."""
    t, x, pc, sub = vtk.reference(0.0), [0.0] * 3, [0.0] * 3, vtk.reference(0)
    if not tree.IntersectWithLine(list(a), list(b), 0.0, t, x, pc, sub):
        return None
    return np.array(x)


camera = Camera(view, W, H)
eye, f, right, upn, tan_half = (camera.eye, camera.forward, camera.right, camera.up,
                                camera.tan_half)
project = camera.project
light = np.array(view["shadow_light_position"])
centre = np.array(view["tool_center"])
radius = view["tool_radius"]


port = np.array(scene["ports"][scene["instrument"]["port"]]["position"], float)
shaft_end = centre + 0.08 * (port - centre) / np.linalg.norm(port - centre)  # as drawn
shaft_points = np.array([centre + k * (shaft_end - centre) for k in np.linspace(0, 1, 17)])


def line_dist(points, a, d):
    """Distances of points (n x 3) from the line a + s d (d unit)."""
    v = points - a
    return np.linalg.norm(v - np.outer(v @ d, d), axis=1)


def seg_dists(q, a, b):
    """Distances of point q from the segments a-b[i] (b: n x 3)."""
    ab = b - a
    t = np.clip(((q - a) @ ab.T) / np.einsum("ij,ij->i", ab, ab), 0, 1)
    return np.linalg.norm(a + t[:, None] * ab - q, axis=1)


# Every second pixel around the probe's image: the tissue the camera sees
# there (not the probe or its shaft in front of it), and whether the
# light's segment to it passes through the probe (shadowed), or well clear
# of the probe and its shaft (lit: the control).
col0, row0, depth0 = project(centre)
reach = int(6 * radius / (depth0 * tan_half) * H / 2)
shadowed, lit = [], []
rows = range(max(0, int(row0) - 2 * reach), min(H, int(row0) + reach), 2)
cols = range(max(0, int(col0) - reach), min(W, int(col0) + reach), 2)
pixels, hits = [], []
for row in rows:
    for col in cols:
        x = (2 * (col + 0.5) / W - 1) * tan_half * W / H
        y = (2 * (row + 0.5) / H - 1) * tan_half
        d = f + x * right + y * upn
        d /= np.linalg.norm(d)
        if line_dist(shaft_points, eye, d).min() < 1.5e-3:
            continue  # the probe's shaft in sight (within the tube drawn)
        if line_dist(centre[None, :], eye, d)[0] < 1.1 * radius:
            continue  # the probe
        p = first_hit(eye, eye + 0.5 * d)
        if p is not None:
            pixels.append((row, col))
            hits.append(p)
hits = np.array(hits)
to_probe = seg_dists(centre, light, hits)
to_shaft = np.min([seg_dists(q, light, hits) for q in shaft_points], axis=0)
shadowed = [px for px, dp in zip(pixels, to_probe) if dp < 0.8 * radius]
lit = [px for px, dp, ds in zip(pixels, to_probe, to_shaft)
       if 1.5 * radius < dp < 3 * radius and ds > 3e-3]

print("pixels under the probe from the light: %d, lit control pixels: %d" %
      (len(shadowed), len(lit)))
check(len(shadowed) >= 20, "the probe's shadow falls on tissue in sight (%d pixels)" % len(shadowed))
check(len(lit) >= 20, "lit tissue in sight around it (%d pixels)" % len(lit))


def mean(lum, pixels):
    return float(np.mean([lum[r, c] for r, c in pixels])) if pixels else float("nan")


dark_on, dark_off = mean(lum_on, shadowed), mean(lum_off, shadowed)
check(dark_on < 0.85 * dark_off,
      "under the probe (from the light) the render with shadows is darker: luminance %.1f "
      "against %.1f without" % (dark_on, dark_off))
lit_on, lit_off = mean(lum_on, lit), mean(lum_off, lit)
check(abs(lit_on - lit_off) <= 0.03 * lit_off,
      "around the shadow the two renders agree: luminance %.1f with, %.1f without" %
      (lit_on, lit_off))
check.exit()
