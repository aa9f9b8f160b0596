"""Shared helpers for the vksph ParaView scripts (imported by open_run.py and render_frame.py).

Needs ParaView's Python (pvpython / pvbatch / the paraview GUI). On Debian 12, python3-paraview
conflicts with python3-vtk9, so tools/setup.sh unpacks it into $BUILD/python3-paraview; run with
    PYTHONPATH=$BUILD/python3-paraview/usr/lib/python3/dist-packages
"""
import os
import sys

from paraview import simple


def run_script(main, name):
    """Runs main(argv) as a pvbatch script. pvbatch crashes in its own teardown after sys.exit()
    once a view has rendered: fall off the end on success, leave with os._exit() on failure."""
    try:
        rc = main(sys.argv[1:])
    except Exception as e:  # noqa: BLE001 - reported, then a nonzero exit
        sys.stderr.write("%s: %s\n" % (name, e))
        rc = 1
    if rc:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(rc)


def run_paths(run):
    """(particles.pvd, surface.pvd or None, boundary.vtu or None) of a run directory or a PVD file."""
    if os.path.isdir(run):
        pvd = os.path.join(run, "particles.pvd")
        base = run
    else:
        pvd = run
        base = os.path.dirname(os.path.abspath(run))
    if not os.path.isfile(pvd):
        raise RuntimeError("vksph: %s: no particles.pvd (is this a vksph run directory?)" % run)
    surface = os.path.join(base, "surface.pvd")
    boundary = os.path.join(base, "boundary.vtu")
    return (pvd, surface if os.path.isfile(surface) else None,
            boundary if os.path.isfile(boundary) else None)


def show_particles(reader, view, spacing=None):
    """Particles as Point Gaussian splats coloured by velocity magnitude."""
    disp = simple.Show(reader, view)
    disp.SetRepresentationType("Point Gaussian")
    if spacing is None:
        b = reader.GetDataInformation().GetBounds()
        n = max(reader.GetDataInformation().GetNumberOfPoints(), 1)
        extent = max(b[1] - b[0], b[3] - b[2], b[5] - b[4], 1e-12)
        dim = 3 if (b[5] - b[4]) > 1e-12 * extent else 2
        spacing = extent / max(n ** (1.0 / dim), 1.0)
    disp.GaussianRadius = 0.5 * spacing
    if "velocity" in reader.PointData.keys():
        simple.ColorBy(disp, ("POINTS", "velocity", "Magnitude"))
        disp.RescaleTransferFunctionToDataRange(True, False)
        disp.SetScalarBarVisibility(view, True)
        lut = simple.GetColorTransferFunction("velocity")
        lut.ApplyPreset("Cool to Warm", True)
    return disp


def open_run(run, view=None):
    """Opens a run's particles (and surface and boundary, when present) in view; returns the particle reader."""
    pvd, surface, boundary = run_paths(run)
    view = view or simple.GetActiveViewOrCreate("RenderView")
    particles = simple.PVDReader(registrationName="particles", FileName=pvd)
    particles.UpdatePipeline(particles.TimestepValues[0] if particles.TimestepValues else 0.0)
    show_particles(particles, view)
    if surface:
        surf = simple.PVDReader(registrationName="surface", FileName=surface)
        sd = simple.Show(surf, view)
        sd.Opacity = 0.6
        simple.ColorBy(sd, None)
        sd.DiffuseColor = [0.35, 0.6, 0.9]
    if boundary:
        wall = simple.XMLUnstructuredGridReader(registrationName="boundary", FileNames=[boundary])
        wd = simple.Show(wall, view)
        wd.SetRepresentationType("Points")
        wd.PointSize = 1.0
        wd.Opacity = 0.15
        simple.ColorBy(wd, None)
    simple.SetActiveSource(particles)
    scene = simple.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    view.ResetCamera()
    return particles
