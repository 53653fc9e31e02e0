# ParaView (pvbatch) screenshot of the obstacle's von Mises stress from a structural_response
# results folder: the snapshot of structure/obstacle.pvd with the largest von Mises value, the
# plate warped by its displacement (scaled so it is visible) and coloured by von Mises, with the
# undeformed outline. Run through scripts/paraview_screenshot (it finds or unpacks pvbatch):
#   pvbatch scripts/paraview_stress_screenshot.py RESULTS_DIR OUTPUT_PNG
import sys
from paraview.simple import *  # noqa: F401,F403 (ParaView's scripting interface)

results, png = sys.argv[1], sys.argv[2]
reader = PVDReader(FileName=results + "/structure/obstacle.pvd")
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]

# the snapshot with the largest von Mises stress
best_t, best_vm = times[0], -1.0
for t in times:
    reader.UpdatePipeline(t)
    lo, hi = reader.PointData["von_mises"].GetRange()
    if hi > best_vm:
        best_t, best_vm = t, hi
reader.UpdatePipeline(best_t)
umax = reader.PointData["displacement"].GetRange(-1)[1]
size = 0.04  # plate size (m), only for the warp factor
scale = 0.1 * size / umax if umax > 0 else 1.0

view = CreateView("RenderView")
view.ViewSize = [1400, 1000]
view.ViewTime = best_t
view.Background = [1, 1, 1]
view.OrientationAxesVisibility = 1
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass

outline = Show(reader, view)
outline.SetRepresentationType("Outline")
outline.AmbientColor = outline.DiffuseColor = [0.3, 0.3, 0.3]

warp = WarpByVector(Input=reader)
warp.Vectors = ["POINTS", "displacement"]
warp.ScaleFactor = scale
d = Show(warp, view)
d.SetRepresentationType("Surface With Edges")
d.EdgeColor = [0.2, 0.2, 0.2]
ColorBy(d, ("POINTS", "von_mises"))
lut = GetColorTransferFunction("von_mises")
lut.ApplyPreset("Turbo", True) if hasattr(lut, "ApplyPreset") else None
lut.RescaleTransferFunction(0.0, best_vm)
d.SetScalarBarVisibility(view, True)
bar = GetScalarBar(lut, view)
bar.Title = "von Mises (Pa)"
bar.ComponentTitle = ""
bar.TitleColor = bar.LabelColor = [0, 0, 0]
bar.RangeLabelFormat = "%-#6.2e"

text = Text(Text="t = %.4f s, peak von Mises %.3g Pa, displacement x %.3g" % (best_t, best_vm, scale))
td = Show(text, view)
td.Color = [0, 0, 0]
td.FontSize = 14
td.WindowLocation = "Upper Center"

# look at the upstream face (the flow comes along +x), from above and the side
view.CameraPosition = [-1.0, 0.6, -0.8]
view.CameraViewUp = [0, 1, 0]
view.ResetCamera()
cam = GetActiveCamera()
cam.Zoom(1.3)
Render(view)
SaveScreenshot(png, view, ImageResolution=[1400, 1000])
print("paraview screenshot: %s (t = %g s, peak von Mises %g Pa, warp x %g)" % (png, best_t, best_vm, scale))
