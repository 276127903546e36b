"""What the laparoscopy checks share: their pass/fail record, and the
geometry they compute without the app: the port's frame and the
instrument's tip from its DOF (the formulas of Filters/Response/hssPort.h),
a session script's rows, and the perspective projection of world points
into a screenshot from the camera hss-app reports (--stats-json "view")."""
import math
import sys

import numpy as np


class Checks:
    """Prints each check as ok / FAIL and remembers the failures."""

    def __init__(self):
        self.failures = []

    def __call__(self, ok, what):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            self.failures.append(what)
        return ok

    def exit(self):
        sys.exit(1 if self.failures else 0)


def port_frame(axis):
    """hss::port::PortFrame: unit (U, V, A), A along the axis."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(a)))] = 1
    u = helper - helper.dot(a) * a
    u /= np.linalg.norm(u)
    return u, np.cross(a, u), a


def script_tips(scene, script_path):
    """(t, tip, instrument) of every row of a 4-DOF session script, the
    shaft through the scene's instrument port."""
    port_name = scene["instrument"]["port"]
    port = np.array(scene["ports"][port_name]["position"], float)
    u, v, a = port_frame(scene["ports"][port_name]["axis"])
    rows = []
    for line in open(script_path):
        if line[0].isdigit():
            f = line.strip().split(",")
            t, pitch, yaw, insertion = (float(x) for x in f[:4])
            d = (math.cos(pitch) * math.cos(yaw) * a + math.cos(pitch) * math.sin(yaw) * u +
                 math.sin(pitch) * v)
            rows.append((t, port + insertion * d, f[6]))
    return rows


class Camera:
    """A vtkCamera as hss-app reports it, and a window of W x H pixels."""

    def __init__(self, view, width, height):
        self.eye = np.array(view["camera_position"], float)
        focal = np.array(view["camera_focal_point"], float)
        self.forward = (focal - self.eye) / np.linalg.norm(focal - self.eye)
        self.right = np.cross(self.forward, np.array(view["camera_view_up"], float))
        self.right /= np.linalg.norm(self.right)
        self.up = np.cross(self.right, self.forward)
        self.tan_half = math.tan(math.radians(view["camera_view_angle_deg"]) / 2)
        self.width, self.height = width, height

    def project(self, p):
        """World point -> (column, row) with rows bottom-up (VTK's image
        order), and its depth along the view."""
        d = np.asarray(p, float) - self.eye
        z = d @ self.forward
        x = (d @ self.right) / (z * self.tan_half) / (self.width / self.height)
        y = (d @ self.up) / (z * self.tan_half)
        return (x + 1) / 2 * self.width, (y + 1) / 2 * self.height, z
