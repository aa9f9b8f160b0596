#!/usr/bin/env python3
"""SPlisHSPlasH side by side with vksph on the same dam break at the same fluid particle count.

Runs SPlisHSPlasH 2.19 (the pysplishsplash cp311 wheel, in a private virtualenv that this script
creates on first use) on its DamBreakModel scene, headless (--no-gui, SimulatorBase.run()), then
`vksph bench` on tools/bench/splishsplash_dam_break.toml (the same tank and water cube) with the
spacing chosen for the same number of fluid particles, and prints particle-updates per second of
both and their ratio. Only fluid particles are counted on both sides (SPlisHSPlasH's walls are
volume maps; vksph's are boundary particles). Never a build or test dependency.

  python3 tools/bench/splishsplash_peer.py [--particles 50000] [--method wcsph,dfsph]
      [--steps 40] [--warmup 5] [--threads N] [--vksph build/vksph] [--grid-sort counting]
      [--venv DIR] [--json FILE]

Known quirks handled here: on Debian 12 the wheel segfaults on import unless
LD_PRELOAD=/lib/x86_64-linux-gnu/libGLdispatch.so.0; touching the simulation after run() returns
segfaults too, so every figure is taken inside the time-step callback. OMP_NUM_THREADS = --threads
(default: all cores); vksph on lavapipe gets LP_NUM_THREADS = the same.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
WHEEL = "pysplishsplash==2.19.0"
GL_DISPATCH = "/lib/x86_64-linux-gnu/libGLdispatch.so.0"
METHODS = {"wcsph": 0, "pcisph": 1, "pbf": 2, "iisph": 3, "dfsph": 4}


def log(msg):
    print(f"peer: {msg}", file=sys.stderr, flush=True)


def ensure_venv(venv):
    py = os.path.join(venv, "bin", "python")
    if os.path.exists(py):
        ok = subprocess.run([py, "-c", "import importlib.util,sys; "
                             "sys.exit(importlib.util.find_spec('pysplishsplash') is None)"],
                            capture_output=True).returncode == 0
        if ok:
            return py
    base = shutil.which("python3.11")
    if not base:
        sys.exit("error: python3.11 is needed for the pysplishsplash cp311 wheel (apt-get install python3.11-venv)")
    log(f"creating {venv} and installing {WHEEL}")
    subprocess.run([base, "-m", "venv", venv], check=True)
    subprocess.run([py, "-m", "pip", "install", "--quiet", WHEEL], check=True)
    return py


def child(args):
    """Inside the virtualenv: one SPlisHSPlasH run; prints one JSON line."""
    import pysplishsplash as sph

    data = os.path.join(os.path.dirname(sys.executable), "data")
    with open(os.path.join(data, "Scenes", "DamBreakModel.json")) as f:
        scene = json.load(f)
    cfg = scene["Configuration"]
    # The fluid block is a 1 m cube on a lattice of spacing 2 r: about (1 / 2r)^3 particles.
    cfg["particleRadius"] = 0.4999 / round(args.particles ** (1.0 / 3.0))
    cfg["simulationMethod"] = METHODS[args.method]
    dt_max = cfg.get("cflMaxTimeStepSize", 0.005)
    scene["RigidBodies"][0]["geometryFile"] = os.path.join(data, "models", "UnitBox.obj")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "scene.json")
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)

    stamps = []
    fluid = [0]

    def on_step():
        sim = sph.Simulation.getCurrent()
        fluid[0] = sim.getFluidModel(0).numActiveParticles()
        stamps.append((time.perf_counter(), sph.TimeManager.getCurrent().getTime()))

    total = args.warmup + args.steps
    # Steps are at most cflMaxTimeStepSize long; stop once enough have been taken.
    base = sph.Exec.SimulatorBase()
    base.init(["splishsplash_peer", "--no-gui", "--no-initial-pause", "--no-cache", "--output-dir", args.out,
               "--stopAt", str(dt_max * (total + 1)), path], "splishsplash_peer")
    base.setTimeStepCB(on_step)
    t0 = time.perf_counter()
    base.run()
    wall = time.perf_counter() - t0
    # The first step after the warm-up is the start of the measured interval.
    if len(stamps) < args.warmup + 2:
        print(json.dumps({"error": f"only {len(stamps)} steps ran"}))
        return
    w = stamps[-1][0] - stamps[args.warmup][0]
    n = len(stamps) - 1 - args.warmup
    sim_t = stamps[-1][1] - stamps[args.warmup][1]
    print(json.dumps({"method": args.method, "fluid_particles": fluid[0], "particle_radius": cfg["particleRadius"],
                      "steps": n, "ms_per_step": 1e3 * w / n, "particle_updates_per_s": fluid[0] * n / w,
                      "simulated_s_per_wall_s": sim_t / w, "total_wall_s": wall,
                      "omp_num_threads": os.environ.get("OMP_NUM_THREADS", "")}), flush=True)


def run_peer(py, method, args):
    env = dict(os.environ)
    if os.path.exists(GL_DISPATCH):
        env["LD_PRELOAD"] = GL_DISPATCH
    env["OMP_NUM_THREADS"] = str(args.threads)
    out = tempfile.mkdtemp(prefix="splishsplash_peer_")
    cmd = [py, os.path.abspath(__file__), "--child", "--method", method, "--particles", str(args.particles),
           "--steps", str(args.steps), "--warmup", str(args.warmup), "--out", out]
    log(f"SPlisHSPlasH {method}, about {args.particles} fluid particles, {args.threads} threads")
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    shutil.rmtree(out, ignore_errors=True)
    for line in reversed(p.stdout.splitlines()):
        if line.startswith("{"):
            r = json.loads(line)
            if "error" not in r:
                return r
            log(r["error"])
            break
    log(f"SPlisHSPlasH failed (exit {p.returncode}); last output:\n" + (p.stdout + p.stderr)[-2000:])
    return None


def run_vksph(n, solver, args):
    env = dict(os.environ)
    env.setdefault("LP_NUM_THREADS", str(args.threads))
    out = tempfile.mktemp(suffix=".json", prefix="vksph_peer_")
    cmd = [args.vksph, "bench", "--scene", os.path.join(HERE, "splishsplash_dam_break.toml"), "--sizes", str(n),
           "--solver", solver, "--precision", "float32", "--steps", str(args.vksph_steps), "--warmup", "2",
           "--timed-steps", "1", "--json", out]
    if args.grid_sort:
        cmd += ["--grid-sort", args.grid_sort]
    log("vksph: " + " ".join(cmd[1:]))
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if p.returncode != 0 or not os.path.exists(out):
        log(f"vksph bench failed (exit {p.returncode}):\n{p.stderr[-2000:]}")
        return None
    with open(out) as f:
        j = json.load(f)
    os.unlink(out)
    for r in j["steps"]:
        r["device"] = j["device"]["name"]
    return j["steps"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--particles", type=int, default=50000, help="fluid particles (default 50000)")
    ap.add_argument("--method", default="wcsph,dfsph", help="SPlisHSPlasH methods (wcsph, dfsph, pcisph, ...)")
    ap.add_argument("--steps", type=int, default=40, help="SPlisHSPlasH steps measured (default 40)")
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--vksph-steps", type=int, default=6, help="vksph steps measured (default 6)")
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--vksph", default=os.path.join(ROOT, "build", "vksph"))
    ap.add_argument("--grid-sort", default="", help="vksph grid sort (default: the scene's)")
    ap.add_argument("--venv", default=os.path.join(os.path.expanduser("~"), ".cache", "vksph", "splishsplash-venv"))
    ap.add_argument("--json", default="", help="also write the results to FILE")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--out", default="", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args)
        return 0
    methods = [m for m in args.method.split(",") if m]
    for m in methods:
        if m not in METHODS:
            ap.error(f"unknown method {m} (one of {', '.join(METHODS)})")
    if not os.access(args.vksph, os.X_OK):
        ap.error(f"no vksph binary at {args.vksph} (build it, or give --vksph)")

    py = ensure_venv(args.venv)
    peers = {m: run_peer(py, m, args) for m in methods}
    n = next((p["fluid_particles"] for p in peers.values() if p), args.particles)
    ours = run_vksph(n, "wcsph", args) or []
    ours += run_vksph(n, "pcisph", args) or []

    print(f"{'who':<30} {'fluid':>9} {'ms/step':>10} {'upd/s':>10} {'sim_s/s':>9}")
    for m, p in peers.items():
        if p:
            print(f"{'SPlisHSPlasH 2.19 ' + m:<30} {p['fluid_particles']:>9} {p['ms_per_step']:>10.1f} "
                  f"{p['particle_updates_per_s']:>10.3g} {p['simulated_s_per_wall_s']:>9.3g}")
    for r in ours:
        who = f"vksph {r['solver']} ({r['grid_sort']})"
        if r["status"] == "ok":
            print(f"{who:<30} {r['fluid_particles']:>9} {r['ms_per_step']:>10.1f} "
                  f"{r['particle_updates_per_s']:>10.3g} {r['simulated_s_per_wall_s']:>9.3g}")
        else:
            print(f"{who:<30} {r['status']}")
    # vksph WCSPH against the peer's WCSPH, vksph PCISPH against the peer's DFSPH (its iterative solver).
    ratios = {}
    for solver, peer in (("wcsph", "wcsph"), ("pcisph", "dfsph"), ("pcisph", "pcisph")):
        p = peers.get(peer)
        for r in ours:
            if r["solver"] == solver and r["status"] == "ok" and p:
                key = f"vksph_{solver}_{r['grid_sort']}/splishsplash_{peer}"
                ratios[key] = r["particle_updates_per_s"] / p["particle_updates_per_s"]
                print(f"ratio {key} (fluid particle-updates/s): {ratios[key]:.3g}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"splishsplash": peers, "vksph": ours, "ratios": ratios, "threads": args.threads}, f, indent=2)
    return 0 if ratios else 1


if __name__ == "__main__":
    sys.exit(main())
