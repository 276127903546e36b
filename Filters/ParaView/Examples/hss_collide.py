"""HSS in ParaView: load a scene of `hss data`, find the contacts between its
meshes with HSS Collision Detection, colour the colliding tetrahedra and save
a screenshot.

  build/bin/hss data --out DATA
  scripts/paraview-plugin.sh build build/paraview
  scripts/paraview-plugin.sh --dir build/paraview run -- \\
      pvpython Filters/ParaView/Examples/hss_collide.py DATA/manifest.json --scene A --png shot.png

(pvbatch and `mpirun -np N pvbatch` run it too; rendering needs an X display,
e.g. xvfb-run.) In the ParaView GUI the same filters are under Filters > HSS.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import hss_paraview  # noqa: E402  (loads nothing by itself)
from paraview import simple  # noqa: E402

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("manifest", help="manifest.json written by `hss data`")
p.add_argument("--scene", default="A", help="scene name in the manifest (default A)")
p.add_argument("--method", type=int, default=0, help="0 hierarchical, 1 uniform, 2 brute force")
p.add_argument("--png", default="hss_collide.png", help="screenshot file")
p.add_argument("--size", type=int, nargs=2, default=[800, 600], metavar=("W", "H"))
a = p.parse_args()

hss_paraview.load_plugin()

# One reader per mesh of the scene; all of them go to the one Input port.
meshes = hss_paraview.open_meshes(hss_paraview.scene_files(a.manifest, a.scene))
detection = simple.HSSCollisionDetection(Input=meshes)
detection.Method = a.method
detection.UpdatePipeline()
print("scene %s: %d objects, %d contacts"
      % (a.scene, len(meshes), detection.GetDataInformation().GetNumberOfPoints()))

view = simple.CreateView("RenderView")
view.ViewSize = a.size
view.OrientationAxesVisibility = 0
view.Background = [1.0, 1.0, 1.0]
try:  # ParaView >= 5.10 uses a palette unless told otherwise
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass

# Output 1: the meshes, translucent, each tetrahedron flagged by CollidingTet.
meshes_out = simple.OutputPort(detection, 1)
objects = simple.Show(meshes_out, view)
objects.ColorArrayName = ["POINTS", ""]
objects.AmbientColor = objects.DiffuseColor = [0.55, 0.65, 0.85]
objects.Opacity = 0.3

# The colliding tetrahedra (CollidingTet = 1), opaque red.
colliding = simple.Threshold(Input=meshes_out)
colliding.Scalars = ["CELLS", "CollidingTet"]
colliding.LowerThreshold = 0.5
colliding.UpperThreshold = 1.5
shown = simple.Show(colliding, view)
shown.Representation = "Surface With Edges"
shown.ColorArrayName = ["POINTS", ""]
shown.AmbientColor = shown.DiffuseColor = [0.85, 0.1, 0.1]
shown.EdgeColor = [0.4, 0.0, 0.0]

# Output 0: the contact vertices, as black points.
contacts = simple.Show(simple.OutputPort(detection, 0), view)
contacts.SetRepresentationType("Points")
contacts.ColorArrayName = ["POINTS", ""]
contacts.AmbientColor = contacts.DiffuseColor = [0.0, 0.0, 0.0]
contacts.PointSize = 5.0

view.ResetCamera()
cam = view.GetActiveCamera()
cam.Elevation(35)
cam.Azimuth(25)
view.ResetCamera()
simple.Render(view)
simple.SaveScreenshot(a.png, view, ImageResolution=a.size)
print("wrote", a.png)
