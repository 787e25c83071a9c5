"""Cost of a Python driver against its C++ twin, measured in the same run.

    PYTHONPATH=build/python /usr/bin/python3 python/bench_driver.py [--particles 2000]

The Python driver is examples/vortex_driver.py's Vortex (numpy, float32 arrays read in place
by the pipeline); the C++ twin is the module's _ReferenceDriver, the same float32 operations
started from a copy of the same arrays. Two figures per driver, as medians over interleaved
repetitions:
  advance       one advance(dt) call from Python (the driver's own work per capture step);
  capture step  one step of run_pipeline's capture loop: advance, the adaptor reading the
                arrays (GIL taken and released), and the recorder binning the particles into
                sensors (TBB), i.e. capture time / capture steps.
"""

import argparse
import os
import statistics
import sys
import time

import numpy as np

# This folder holds the package's sources (interaction_landscapes/ without the compiled
# module); the package to import is the built or installed one on PYTHONPATH.
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != HERE]
sys.path.insert(0, os.path.join(HERE, "examples"))

import interaction_landscapes as il  # noqa: E402
from interaction_landscapes import _core  # noqa: E402
from vortex_driver import Vortex  # noqa: E402

SETTINGS = {"interaction_space": {"margin": 1.5},
            "capture": {"dt_seconds": 0.025, "duration_seconds": 4.0}}


def twin(driver):
    """The C++ driver with the Python driver's current state and parameters."""
    return _core._ReferenceDriver(driver.ids, driver.positions, center=(driver.cx, driver.cy),
                                  radius=(1.0 / driver.inv_r2) ** 0.5, bottom=driver.top - driver.height,
                                  top=driver.top, omega=driver.omega, rise=driver.rise)


def advance_seconds(driver, steps, dt=0.025):
    start = time.perf_counter()
    for _ in range(steps):
        driver.advance(dt)
    return (time.perf_counter() - start) / steps


def capture_step_seconds(driver, threads):
    sig = il.run_pipeline("builtin:chair", driver, settings=SETTINGS, seed=1, threads=threads)
    steps = sig.stats["frames"] - 1  # frame 0 is recorded before the first advance
    return sig.run["timings_seconds"]["capture"] / steps, sig


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--particles", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--steps", type=int, default=1000, help="advance calls per repetition")
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args()

    adv = {"python": [], "c++": []}
    cap = {"python": [], "c++": []}
    same = True
    for _ in range(args.repeats):  # interleaved, so that drift of the machine hits both
        py = Vortex(count=args.particles, seed=1)
        cpp = twin(py)
        adv["python"].append(advance_seconds(py, args.steps))
        adv["c++"].append(advance_seconds(cpp, args.steps))
        py = Vortex(count=args.particles, seed=1)
        cpp = twin(py)
        t_py, sig_py = capture_step_seconds(py, args.threads)
        t_cpp, sig_cpp = capture_step_seconds(cpp, args.threads)
        cap["python"].append(t_py)
        cap["c++"].append(t_cpp)
        same = same and np.array_equal(sig_py.histograms, sig_cpp.histograms)

    med = {k: {d: statistics.median(v[d]) for d in v} for k, v in (("advance", adv), ("capture", cap))}
    print(f"{args.particles} particles, {args.repeats} interleaved repetitions, medians "
          f"({os.cpu_count()} CPUs, threads {args.threads or 'all'})")
    print(f"{'':16}{'python ms':>12}{'c++ ms':>12}{'ratio':>8}")
    for name, label in (("advance", "advance"), ("capture", "capture step")):
        p, c = med[name]["python"] * 1e3, med[name]["c++"] * 1e3
        print(f"{label:16}{p:12.4f}{c:12.4f}{p / c:8.2f}")
    print("signatures of the two drivers identical:", same)


if __name__ == "__main__":
    main()
