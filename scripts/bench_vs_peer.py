#!/usr/bin/python3
"""Time to solution and peak memory beside SPlisHSPlasH, on the peer's own dam break.

Runs this project's build/tests/bench/sph_time_to_solution and SPlisHSPlasH's SPHSimulator
one after the other (interleaved, each radius in turn, `--repeats` rounds) on the peer's
data/Scenes/DamBreakModel.json, and prints a Markdown table: fluid particles, steps, the
whole process's wall time (what a user waits for, set-up included: the peer builds its
volume map first), the stepping time alone, and peak RSS per fluid particle.

The peer's scene is copied with only particleRadius and stopAt changed, exports off and
the tank mesh's path made absolute; everything else (DFSPH, CFL 1, 5 ms, tolerances 0.05 %
and 0.1 %, standard viscosity 0.01, volume maps) is the peer's file. This project runs the
same geometry, tolerances and viscosity model (tests/bench/sph_time_to_solution.cpp), once
with its own particle mass (blocks at rest density) and once with the peer's (0.8 of it:
the peer's blocks start 20 % under-dense), see --volume-factors. --peer-akinci also runs
the peer with Akinci boundary particles (its boundaryHandlingMethod 0), the like-for-like
partner of this project's default boundary model.

  scripts/bench_vs_peer.py --peer ~/SPlisHSPlasH/bin/SPHSimulator \\
      --peer-scene ~/SPlisHSPlasH/data/Scenes/DamBreakModel.json --radii 0.0125 0.01 0.008

Build the peer as its README says (Release; -DUSE_AVX=ON -DUSE_OpenMP=ON for its best
speed). Both run on `--threads` threads (OMP_NUM_THREADS for the peer).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time


def run(cmd, env=None):
    """Runs cmd; returns (stdout, wall seconds, peak RSS bytes of that process alone)."""
    start = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                            text=True)
    out = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.monotonic() - start
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        sys.exit(f"bench_vs_peer: {cmd[0]} failed ({proc.returncode}):\n{out[-2000:]}")
    return out, wall, usage.ru_maxrss * 1024


def ours(binary, radius, seconds, threads, volume_factor, model):
    out, wall, rss = run([binary, "--radius", str(radius), "--time", str(seconds),
                          "--threads", str(threads), "--viscosity-model", "standard",
                          "--viscosity", "0.01", "--volume-factor", str(volume_factor),
                          "--boundary-model", model])
    r = json.loads(out.strip().splitlines()[-1])
    return {"fluid": r["fluid_particles"], "steps": r["steps"], "wall": wall,
            "stepping": r["wall_s"], "rss": rss}


def peer(binary, scene_path, radius, seconds, threads, work, akinci=False):
    scene = json.load(open(scene_path))
    cfg = scene["Configuration"]
    cfg["particleRadius"] = radius
    cfg["stopAt"] = seconds
    if akinci:
        cfg["boundaryHandlingMethod"] = 0  # Akinci 2012 boundary particles
    for key in ("enableVTKExport", "enablePartioExport", "enableRigidBodyExport",
                "enableRigidBodyVTKExport", "enableStateExport"):
        cfg[key] = False
    base = os.path.dirname(os.path.abspath(scene_path))
    for body in scene.get("RigidBodies", []):
        body["geometryFile"] = os.path.normpath(os.path.join(base, body["geometryFile"]))
    path = os.path.join(work, f"DamBreakModel_r{radius}{'_akinci' if akinci else ''}.json")
    json.dump(scene, open(path, "w"), indent=1)
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    out, wall, rss = run([binary, "--no-gui", "--no-cache", "--output-dir",
                          os.path.join(work, "out"), path], env)

    def last(pattern):
        found = re.findall(pattern, out)
        if not found:
            sys.exit(f"bench_vs_peer: the peer's log has no '{pattern}'")
        return float(found[-1])

    # The peer's timers: the sum over steps and the mean per step give the step count.
    step_sum_ms = last(r"Time sum: SimStep: ([0-9.eE+-]+) ms")
    step_mean_ms = last(r"Average time: SimStep: ([0-9.eE+-]+) ms")
    fluid = re.findall(r"Number of (?:fluid )?particles: (\d+)", out)
    return {"fluid": int(fluid[-1]) if fluid else None, "steps": round(step_sum_ms / step_mean_ms),
            "wall": wall, "stepping": step_sum_ms / 1000, "rss": rss}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--peer", required=True, help="SPlisHSPlasH's SPHSimulator")
    ap.add_argument("--peer-scene", required=True, help="its data/Scenes/DamBreakModel.json")
    ap.add_argument("--ours", default=os.path.join(os.path.dirname(__file__), "..", "build",
                                                   "tests", "bench", "sph_time_to_solution"))
    ap.add_argument("--radii", type=float, nargs="+", default=[0.0125, 0.01, 0.008])
    ap.add_argument("--time", type=float, default=0.25, help="simulated seconds")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--volume-factors", type=float, nargs="+", default=[1.0, 0.8],
                    help="this project's runs: particle volume / lattice volume (1: blocks at "
                    "rest density; 0.8: the peer's mass per particle)")
    ap.add_argument("--boundary-models", nargs="+", default=["particles", "distance"],
                    help="this project's boundary models (SolverSettings::boundary_model)")
    ap.add_argument("--peer-akinci", action="store_true",
                    help="also run the peer with Akinci boundary particles (its "
                    "boundaryHandlingMethod 0) instead of its scene's volume maps")
    ap.add_argument("--json", help="also write every run here (JSON lines)")
    a = ap.parse_args()
    rows, akinci = [], []
    with tempfile.TemporaryDirectory() as work:
        for repeat in range(a.repeats):
            for radius in a.radii:
                p = peer(a.peer, a.peer_scene, radius, a.time, a.threads, work)
                print(f"r = {radius}: peer {p['wall']:.1f} s", file=sys.stderr)
                if a.peer_akinci:
                    pa = peer(a.peer, a.peer_scene, radius, a.time, a.threads, work, akinci=True)
                    akinci.append({"radius": radius, "repeat": repeat, "peer_akinci": pa})
                    print(f"r = {radius}: peer with Akinci boundaries {pa['wall']:.1f} s",
                          file=sys.stderr)
                for factor in a.volume_factors:
                    for model in a.boundary_models:
                        o = ours(a.ours, radius, a.time, a.threads, factor, model)
                        rows.append({"radius": radius, "repeat": repeat, "volume_factor": factor,
                                     "boundary": model, "ours": o, "peer": p})
                        print(f"r = {radius}, volume factor {factor}, {model}: ours "
                              f"{o['wall']:.1f} s", file=sys.stderr)
    if a.json:
        with open(a.json, "w") as f:
            for row in rows + akinci:
                f.write(json.dumps(row) + "\n")
    print(f"{a.time} s simulated, {a.threads} threads\n")
    print("| r (m) | volume factor | boundary | fluid particles | steps (ours / peer) "
          "| time to solution, s (ours / peer) | peer ÷ ours | stepping, s (ours / peer) "
          "| peak RSS per fluid particle, B (ours / peer) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        o, p = row["ours"], row["peer"]
        print(f"| {row['radius']} | {row['volume_factor']} | {row['boundary']} "
              f"| {o['fluid']:,} / {p['fluid']:,} "
              f"| {o['steps']} / {p['steps']} "
              f"| {o['wall']:.1f} / {p['wall']:.1f} | {p['wall'] / o['wall']:.2f} "
              f"| {o['stepping']:.1f} / {p['stepping']:.1f} "
              f"| {o['rss'] / o['fluid']:.0f} / {p['rss'] / p['fluid']:.0f} |")
    if akinci:
        print("\nThe peer with Akinci boundary particles:\n")
        print("| r (m) | fluid particles | steps | time to solution, s | stepping, s "
              "| peak RSS per fluid particle, B |")
        print("|---|---|---|---|---|---|")
        for row in akinci:
            p = row["peer_akinci"]
            print(f"| {row['radius']} | {p['fluid']:,} | {p['steps']} | {p['wall']:.1f} "
                  f"| {p['stepping']:.1f} | {p['rss'] / p['fluid']:.0f} |")


if __name__ == "__main__":
    main()
