# ParaView (pvbatch) screenshot of the obstacle's stress from a structural_response results
# folder. FIELD von_mises (default): the snapshot of structure/obstacle.pvd with the largest von
# Mises value, the plate warped by its displacement (scaled so it is visible) and coloured by von
# Mises, with the undeformed outline. FIELD envelope_max_von_mises, envelope_max_principal or
# envelope_principal_range: the time envelope of the recovered stress (per node, over the whole
# run) on the last snapshot, the plate undeformed. Run through scripts/paraview_screenshot (it
# finds or unpacks pvbatch):
#   pvbatch scripts/paraview_stress_screenshot.py RESULTS_DIR OUTPUT_PNG [FIELD]
import json
import os
import sys
from paraview.simple import *  # noqa: F401,F403 (ParaView's scripting interface)

results, png = sys.argv[1], sys.argv[2]
field = sys.argv[3] if len(sys.argv) > 3 else "von_mises"
envelope = field.startswith("envelope_")
reader = PVDReader(FileName=results + "/structure/obstacle.pvd")
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
if field not in reader.PointData.keys():
    raise SystemExit("paraview_stress_screenshot: FIELD %s is not in %s/structure/obstacle.pvd "
                     "(point fields: %s)" % (field, results, ", ".join(reader.PointData.keys())))

# the snapshot with the largest value of the field (the envelope's is the last)
best_t, best_vm = times[0], -1.0
for t in ([times[-1]] if envelope else times):
    reader.UpdatePipeline(t)
    lo, hi = reader.PointData[field].GetRange()
    if hi > best_vm:
        best_t, best_vm = t, hi
reader.UpdatePipeline(best_t)
umax = reader.PointData["displacement"].GetRange(-1)[1]
size = 0.04  # plate size (m), only for the warp factor
scale = 0.0 if envelope else (0.1 * size / umax if umax > 0 else 1.0)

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
ColorBy(d, ("POINTS", field))
lut = GetColorTransferFunction(field)
lut.ApplyPreset("Turbo", True) if hasattr(lut, "ApplyPreset") else None
lut.RescaleTransferFunction(0.0, best_vm)
d.SetScalarBarVisibility(view, True)
bar = GetScalarBar(lut, view)
bar.Title = field.replace("_", " ") + " (Pa)"
bar.ComponentTitle = ""
bar.TitleColor = bar.LabelColor = [0, 0, 0]
bar.RangeLabelFormat = "%-#6.2e"

if envelope:
    label = "%s over the run (to t = %.4f s), largest %.3g Pa" % (field.replace("_", " "), best_t, best_vm)
else:
    label = "t = %.4f s, peak von Mises %.3g Pa, displacement x %.3g" % (best_t, best_vm, scale)
summary = os.path.join(results, "summary.json")
if os.path.exists(summary):
    build = json.load(open(summary)).get("build_commit")
    if build:
        label += "  (build %s)" % build
text = Text(Text=label)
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
print("paraview screenshot: %s (%s, t = %g s, largest %g Pa, warp x %g)" % (png, field, best_t, best_vm, scale))
