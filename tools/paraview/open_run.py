"""Open a vksph run in ParaView: DIR/particles.pvd as Point Gaussian splats coloured by velocity
magnitude, plus DIR/surface.pvd (from `vksph surface`) and DIR/boundary.vtu when present.

Usage:
    VKSPH_RUN=DIR paraview --script=tools/paraview/open_run.py      # the ParaView GUI
    pvpython tools/paraview/open_run.py DIR                          # an interactive window

On Debian 12 pvpython needs ParaView's Python modules, which tools/setup.sh unpacks privately:
    PYTHONPATH=$BUILD/python3-paraview/usr/lib/python3/dist-packages pvpython tools/paraview/open_run.py DIR
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)) if "__file__" in globals() else
                os.path.join(os.getcwd(), "tools", "paraview"))

import paraview  # noqa: E402
from paraview import simple  # noqa: E402

import vksph_pv  # noqa: E402


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    run = args[0] if args else os.environ.get("VKSPH_RUN")
    if not run:
        raise RuntimeError("usage: pvpython open_run.py DIR   (or VKSPH_RUN=DIR paraview --script=open_run.py)")
    view = simple.GetActiveViewOrCreate("RenderView")
    vksph_pv.open_run(run, view)
    simple.Render(view)
    if not paraview.fromGUI:
        simple.Interact(view)


main()
