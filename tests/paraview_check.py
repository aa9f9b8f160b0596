"""Check that ParaView itself reads a vksph PVD time series.

Usage: pvbatch tests/paraview_check.py FILE.pvd     (or pvpython)
Prints one JSON line: {"times": [...], "frames": N, "first_points": N, "last_points": N,
"arrays": [point array names], "last_time": T}; exits nonzero when the file cannot be read.
"""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools", "paraview"))

import vksph_pv  # noqa: E402


def main(argv):
    if len(argv) != 1:
        sys.stderr.write("usage: pvbatch paraview_check.py FILE.pvd\n")
        return 2
    if not os.path.isfile(argv[0]):
        sys.stderr.write("paraview_check: %s: no such file\n" % argv[0])
        return 1
    from paraview import simple
    reader = simple.PVDReader(FileName=argv[0])
    times = list(reader.TimestepValues) if reader.TimestepValues else []
    if not times:
        # A one-entry collection reports a scalar (or nothing) instead of a list.
        tv = reader.TimestepValues
        times = [float(tv)] if tv not in (None, []) else []
    if not times:
        sys.stderr.write("paraview_check: %s: no time steps\n" % argv[0])
        return 1
    reader.UpdatePipeline(times[0])
    first = reader.GetDataInformation().GetNumberOfPoints()
    reader.UpdatePipeline(times[-1])
    info = reader.GetDataInformation()
    last = info.GetNumberOfPoints()
    arrays = [reader.PointData.GetArray(i).GetName() for i in range(len(reader.PointData))]
    print(json.dumps({"times": times, "frames": len(times), "first_points": first, "last_points": last,
                      "arrays": arrays, "last_time": times[-1]}))
    return 0


vksph_pv.run_script(main, "paraview_check")
