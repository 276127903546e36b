#!/usr/bin/env python3
"""Writes Data/scenes/excision-demo.csv, the scripted excision of
Data/scenes/excision.json: the scalpel's edge (25 mm ahead of the tool's
centre, across the shaft) sweeps the plane 2 mm below the tumour's lowest
point in strips across the kidney's border, then the grasper comes down on
the tumour, closes and lifts it 12 mm. The rows give the instrument's 4 DOF
through the port (t,pitch,yaw,insertion,roll,jaw,instrument), every 10 ms.

usage: make_excision_demo.py DATA_DIR SCENE.json OUT.csv"""
import json
import math
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def points(path):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return vtk_to_numpy(r.GetOutput().GetPoints().GetData())


def port_frame(axis):
    """hss::port::PortFrame: (U, V, A)."""
    a = np.asarray(axis, float)
    a /= np.linalg.norm(a)
    k = int(np.argmin(np.abs(a)))
    helper = np.zeros(3)
    helper[k] = 1
    u = helper - helper.dot(a) * a
    u /= np.linalg.norm(u)
    return u, np.cross(a, u), a


def dof(port, frame, tip):
    u, v, a = frame
    w = tip - port
    s = np.linalg.norm(w)
    d = w / s
    return math.asin(max(-1.0, min(1.0, d.dot(v)))), math.atan2(d.dot(u), d.dot(a)), s


def main():
    data, scene_path, out = sys.argv[1:4]
    scene = json.load(open(scene_path))
    port = np.array(scene["ports"]["right"]["position"], float)
    frame = port_frame(scene["ports"]["right"]["axis"])
    tool = points(data + "/tool.vtu")
    tumour = points(data + "/tumour.vtu")
    start = (tool.min(0) + tool.max(0)) / 2  # the tool's centre: the tip
    blade = np.array(scene["cut"]["blade"], float).reshape(2, 3)
    mid = blade.mean(0)
    n = -mid / np.linalg.norm(mid)  # out of the tissue, along the shaft
    a = blade[1] - blade[0]
    a /= np.linalg.norm(a)  # along the edge
    b = np.cross(n, a)  # the strips' direction
    # The edge's plane: 2 mm below the tumour's lowest point along n.
    low = (tumour @ n).min()
    plane = low - 0.002
    lift0 = start + (plane - (start + mid) @ n) * n  # tip with the edge in the plane, over the tumour
    centre = (tumour.min(0) + tumour.max(0)) / 2
    rel = lambda x, y: lift0 + x * a + y * b  # noqa: E731
    # Tip path: (time, tip, jaw, instrument) waypoints.
    way = []
    t = 0.0
    speed = 0.04  # m/s while cutting
    pos = start

    def go(p, v, jaw=0.0, kind="scalpel"):
        nonlocal t, pos
        dist = np.linalg.norm(p - pos)
        t += max(dist / v, 0.02)
        way.append((t, p.copy(), jaw, kind))
        pos = p

    way.append((0.0, start.copy(), 0.0, "scalpel"))
    # Into the plane, off to the side (outside the kidney), then the strips.
    offs = (centre - lift0) @ a, (centre - lift0) @ b
    ca, cb = offs
    strips = np.arange(-26e-3, 21e-3, 5e-3) + ca
    go(rel(strips[0], -27e-3 + cb) + 0 * n, 0.02)
    for i, x in enumerate(strips):
        y0, y1 = (-27e-3 + cb, 27e-3 + cb) if i % 2 == 0 else (27e-3 + cb, -27e-3 + cb)
        go(rel(x, y0), 0.02)
        go(rel(x, y1), speed)
    # The grasper (the edge cuts no more), over the tumour, down onto its top.
    t += 0.2
    way.append((t, pos.copy(), 0.0, "grasper"))
    over = rel(ca, cb)
    go(over + 0.004 * n, 0.02, 0.0, "grasper")
    top = (tumour @ n).max()
    radius = (tool.max(0) - tool.min(0)).max() / 2
    # The sphere 1 mm above the tumour's top (pressing a freed piece would
    # push it away); the jaws hold what is within instrument.grasp_radius.
    touch = centre + (top - centre @ n + radius + 0.001) * n
    go(touch, 0.01, 0.0, "grasper")
    t += 0.3
    way.append((t, pos.copy(), 1.0, "grasper"))  # the jaws close
    t += 0.2
    way.append((t, pos.copy(), 1.0, "grasper"))
    go(touch + 0.012 * n, 0.005, 1.0, "grasper")  # lift 12 mm
    t += 1.0
    way.append((t, pos.copy(), 1.0, "grasper"))
    # Rows every 10 ms along the waypoints (linear in the tip).
    rows = []
    k = 0
    dt = 0.01
    T = way[-1][0]
    for i in range(int(round(T / dt)) + 1):
        tt = min(i * dt, T)
        while k + 1 < len(way) - 1 and way[k + 1][0] < tt:
            k += 1
        t0, p0, j0, k0 = way[k]
        t1, p1, j1, k1 = way[k + 1]
        s = 0.0 if t1 <= t0 else min(1.0, max(0.0, (tt - t0) / (t1 - t0)))
        tip = p0 + s * (p1 - p0)
        jaw = j0 if s < 1 else j1
        kind = k0 if s < 1 else k1
        pitch, yaw, ins = dof(port, frame, tip)
        rows.append((tt, pitch, yaw, ins, 0.0, jaw, kind))
    with open(out, "w") as f:
        f.write("# Scripted excision of Data/scenes/excision.json (Testing/Laparoscopy/make_excision_demo.py):\n")
        f.write("# the scalpel's edge sweeps the plane %.1f mm below the tumour's lowest point, then the\n" % 2.0)
        f.write("# grasper lifts the tumour 12 mm. The instrument's 4 DOF through the right port.\n")
        f.write("t,pitch,yaw,insertion,roll,jaw,instrument\n")
        for r in rows:
            f.write("%.2f,%.9f,%.9f,%.9f,%g,%g,%s\n" % r)
    print("%d rows, %.2f s; edge plane %.4f m along n, tumour lowest %.4f m" % (len(rows), T, plane, low))


main()
