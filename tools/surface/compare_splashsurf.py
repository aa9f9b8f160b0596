#!/usr/bin/env python3
"""Benchmark `vksph surface` against splashsurf on the same particles with matching parameters.

Run with a Python that has vtk and numpy (Debian: python3-vtk9, python3-numpy). splashsurf is
not a dependency of vksph: install it into a private venv and point SPLASHSURF_PYTHON at it:
    python3 -m venv /tmp/splashsurf-venv && /tmp/splashsurf-venv/bin/pip install pysplashsurf
    SPLASHSURF_PYTHON=/tmp/splashsurf-venv/bin/python tools/surface/compare_splashsurf.py build/vksph
Without it only vksph is timed.

Parameters match: our volume V = dx^3 is splashsurf's (4/3) pi r^3, so r = dx (3 / 4 pi)^(1/3);
our support 2 dx is splashsurf's 2 h, so h = dx; cell 0.5 dx; iso 0.6. Input: a lattice ball
with 10 % jitter (seeded). Prints one table row per size: particles/s and triangles/s of each,
the time ratio (vksph / splashsurf), triangle counts and whether each mesh is closed (every edge
shared by two triangles in opposite directions).
"""
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
import vtk
from vtk.util import numpy_support as ns

DX = 0.01


def ball(n, seed=1):
    R = (3 * n / (4 * np.pi)) ** (1 / 3) * DX
    m = int(R / DX) + 1
    g = np.arange(-m, m + 1) * DX
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    P = P[(P ** 2).sum(1) <= R * R]
    rng = np.random.default_rng(seed)
    return (P + rng.uniform(-0.1 * DX, 0.1 * DX, P.shape)).astype(np.float32)


def write_vtu(path, P):
    pts = vtk.vtkPoints()
    pts.SetData(ns.numpy_to_vtk(P, deep=1))
    ug = vtk.vtkUnstructuredGrid()
    ug.SetPoints(pts)
    n = len(P)
    cells = vtk.vtkCellArray()
    offsets = ns.numpy_to_vtkIdTypeArray(np.arange(n + 1, dtype=np.int64), deep=1)
    conn = ns.numpy_to_vtkIdTypeArray(np.arange(n, dtype=np.int64), deep=1)
    cells.SetData(offsets, conn)
    ug.SetCells(vtk.VTK_VERTEX, cells)
    w = vtk.vtkXMLUnstructuredGridWriter()
    w.SetFileName(path)
    w.SetInputData(ug)
    w.SetDataModeToBinary()  # base64: splashsurf's reader needs it
    w.SetHeaderTypeToUInt64()
    w.Write()


def read_mesh(path):
    r = vtk.vtkPLYReader()
    r.SetFileName(path)
    r.Update()
    poly = r.GetOutput()
    conn = ns.vtk_to_numpy(poly.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    return conn


def closed(tris):
    if len(tris) == 0:
        return True
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    key = np.minimum(e[:, 0], e[:, 1]).astype(np.int64) << 32 | np.maximum(e[:, 0], e[:, 1])
    sign = np.where(e[:, 0] < e[:, 1], 1, -1)
    order = np.argsort(key, kind="stable")
    key, sign = key[order], sign[order]
    uniq, start, count = np.unique(key, return_index=True, return_counts=True)
    if not np.all(count == 2):
        return False
    return bool(np.all(np.add.reduceat(sign, start) == 0))


def run_vksph(vksph, vtu, out):
    t = time.time()
    p = subprocess.run([vksph, "surface", vtu, "--spacing", str(DX), "-o", out], capture_output=True, text=True,
                       encoding="utf-8", errors="replace")
    wall = time.time() - t
    if p.returncode != 0:
        sys.exit("vksph surface failed: " + p.stdout + p.stderr)
    ms = float(re.search(r"reconstruct ([0-9.]+) ms", p.stdout).group(1))
    return wall, ms / 1000.0


def run_splashsurf(py, vtu, out):
    r = DX * (3 / (4 * np.pi)) ** (1 / 3)
    args = ["splashsurf", "reconstruct", vtu, "-o", out, f"-r={r}", f"-l={DX / r}", f"-c={0.5 * DX / r}", "-t=0.6",
            "--mt-particles=on"]
    code = f"import pysplashsurf; pysplashsurf.run_splashsurf({args!r})"
    t = time.time()
    p = subprocess.run([py, "-c", code], capture_output=True, text=True, encoding="utf-8", errors="replace")
    wall = time.time() - t
    log = p.stdout + p.stderr
    if p.returncode != 0:
        sys.exit("splashsurf failed: " + log[-2000:])
    m = re.search(r"surface reconstruction[^:]*: [0-9.]+%, ([0-9.]+)ms avg", log)
    return wall, (float(m.group(1)) / 1000.0 if m else float("nan"))


def main():
    vksph = sys.argv[1] if len(sys.argv) > 1 else "build/vksph"
    sizes = [int(s) for s in (sys.argv[2].split(",") if len(sys.argv) > 2 else ["10000", "100000", "1000000"])]
    py = os.environ.get("SPLASHSURF_PYTHON", "")
    print("particles | vksph s (wall) | vksph Mparticles/s | vksph Mtriangles/s | vksph triangles | closed"
          " | splashsurf s (wall) | splashsurf triangles | closed | time ratio vksph/splashsurf (compute, wall)")
    with tempfile.TemporaryDirectory() as d:
        for n in sizes:
            P = ball(n)
            vtu = os.path.join(d, f"ball_{n}.vtu")
            write_vtu(vtu, P)
            ours = os.path.join(d, f"ours_{n}.ply")
            w, c = run_vksph(vksph, vtu, ours)
            t_ours = read_mesh(ours)
            row = (f"{len(P)} | {c:.3f} ({w:.2f}) | {len(P) / c / 1e6:.3f} | {len(t_ours) / c / 1e6:.3f} | "
                   f"{len(t_ours)} | {closed(t_ours)}")
            if py:
                theirs = os.path.join(d, f"theirs_{n}.ply")
                sw, sc = run_splashsurf(py, vtu, theirs)
                t_theirs = read_mesh(theirs)
                row += (f" | {sc:.3f} ({sw:.2f}) | {len(t_theirs)} | {closed(t_theirs)} | {c / sc:.2f}, {w / sw:.2f}")
            print(row, flush=True)


if __name__ == "__main__":
    main()
