"""Render one frame of a vksph run to a PNG (particles as Point Gaussian splats coloured by velocity
magnitude; the surface too when DIR/surface.pvd exists).

Usage:
    xvfb-run -a pvbatch tools/paraview/render_frame.py DIR out.png [K] [--size WxH]
K is the output-frame index (0 = the initial state); without it the last frame is rendered.
On Debian 12 pvbatch needs ParaView's Python modules, which tools/setup.sh unpacks privately:
    PYTHONPATH=$BUILD/python3-paraview/usr/lib/python3/dist-packages xvfb-run -a pvbatch ...
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from paraview import simple  # noqa: E402

import vksph_pv  # noqa: E402


def main(argv):
    size = [1280, 720]
    rest = []
    i = 0
    while i < len(argv):
        if argv[i] == "--size" and i + 1 < len(argv):
            w, h = argv[i + 1].lower().split("x")
            size = [int(w), int(h)]
            i += 2
            continue
        rest.append(argv[i])
        i += 1
    if len(rest) not in (2, 3):
        sys.stderr.write(__doc__)
        return 2
    run, png = rest[0], rest[1]
    view = simple.CreateView("RenderView")
    view.ViewSize = size
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 0
    particles = vksph_pv.open_run(run, view)
    times = list(particles.TimestepValues) or [0.0]
    k = int(rest[2]) if len(rest) == 3 else len(times) - 1
    if not -len(times) <= k < len(times):
        sys.stderr.write("vksph: frame %d out of range: the run has %d frames\n" % (k, len(times)))
        return 2
    t = times[k]
    view.ViewTime = t
    particles.UpdatePipeline(t)
    disp = simple.GetDisplayProperties(particles, view)
    if "velocity" in particles.PointData.keys():
        disp.RescaleTransferFunctionToDataRange(False, True)
        bar = simple.GetScalarBar(simple.GetColorTransferFunction("velocity"), view)
        bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]
    simple.Render(view)
    view.ResetCamera()
    simple.SaveScreenshot(png, view, ImageResolution=size)
    if not os.path.isfile(png) or os.path.getsize(png) == 0:
        sys.stderr.write("vksph: %s was not written\n" % png)
        return 1
    print("%s: frame %d, t = %.9g s" % (png, k if k >= 0 else len(times) + k, t))
    return 0


vksph_pv.run_script(main, "render_frame")
