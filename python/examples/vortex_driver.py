"""A motion driver written in Python: particles swirling around a chair.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/vortex_driver.py [-o OUT]

The driver follows the protocol of docs/python.md: `advance(dt)` plus the arrays `ids`
(uint64), `positions` and `velocities` (float32, (n, 3)). Arrays of exactly these types are
read in place by the C++ pipeline, without a copy. It runs twice: through run_pipeline on a
mesh, and as the driver type "vortex" of a scene file, next to the built-in types.
"""

import argparse
import json
import os
import tempfile

import numpy as np

import interaction_landscapes as il


# --- the driver: everything a user writes starts here ---------------------------------
class Vortex:
    """Particles circling the vertical axis through `center`, fastest near the axis, and
    rising; a particle that passes `top` re-enters at the bottom with a fresh id."""

    def __init__(self, count=2000, center=(0.0, 0.0), radius=1.5, bottom=0.0, top=3.0,
                 omega=3.0, rise=0.4, seed=0):
        rng = np.random.default_rng(seed)
        self.cx, self.cy = center
        self.top, self.height, self.rise = top, top - bottom, rise
        self.omega, self.inv_r2 = omega, 1.0 / (radius * radius)
        r = radius * np.sqrt(rng.random(count))
        theta = 2.0 * np.pi * rng.random(count)
        z = rng.uniform(bottom, top, count)
        self.ids = np.arange(count, dtype=np.uint64)
        self.positions = np.column_stack(
            [self.cx + r * np.cos(theta), self.cy + r * np.sin(theta), z]).astype(np.float32)
        self.velocities = np.empty_like(self.positions)
        dx, dy = self.positions[:, 0] - self.cx, self.positions[:, 1] - self.cy
        w = self._angular_speed(dx, dy)
        self.velocities[:, 0], self.velocities[:, 1], self.velocities[:, 2] = -w * dy, w * dx, rise
        self.next_id = count

    def _angular_speed(self, dx, dy):
        return self.omega / (1.0 + (dx * dx + dy * dy) * self.inv_r2)

    def advance(self, dt):
        p, v = self.positions, self.velocities
        dx, dy = p[:, 0] - self.cx, p[:, 1] - self.cy
        w = self._angular_speed(dx, dy)
        c, s = np.cos(w * dt), np.sin(w * dt)
        nx, ny = c * dx - s * dy, s * dx + c * dy
        p[:, 0], p[:, 1] = self.cx + nx, self.cy + ny
        p[:, 2] += self.rise * dt
        v[:, 0], v[:, 1], v[:, 2] = -w * ny, w * nx, self.rise
        out = p[:, 2] > self.top
        k = int(np.count_nonzero(out))
        if k:  # re-entering particles are new particles: new ids (docs/python.md)
            p[out, 2] -= self.height
            self.ids[out] = np.arange(self.next_id, self.next_id + k, dtype=np.uint64)
            self.next_id += k
# --- the driver ends here -----------------------------------------------------------------


def vortex_factory(settings, context):
    """Builds the scene-file driver type "vortex" from its JSON keys."""
    return Vortex(count=settings.get("particle_count", 2000),
                  radius=settings.get("radius", 1.5), top=settings.get("top", 3.0),
                  omega=settings.get("omega", 3.0), seed=context.seed)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default=None, help="folder for the scene run's files")
    args = parser.parse_args()

    # 1. A driver object run directly through the pipeline, around the library's chair.
    sig = il.run_pipeline("builtin:chair", Vortex(seed=1), name="vortex_chair", seed=1,
                          settings={"interaction_space": {"margin": 1.5}})
    print(f"run_pipeline: {sig.stats['particles']} particles seen, "
          f"{sig.run['samples']} samples, capture {sig.run['timings_seconds']['capture']:.3f} s")

    # 2. The same driver as a scene-file type.
    drivers = il.DriverRegistry()
    drivers.add("vortex", vortex_factory)
    scene = {
        "name": "vortex_chair",
        "object": {"mesh": "builtin:chair"},
        "interaction_space": {"margin": 1.5},
        "drivers": [{"type": "vortex", "particle_count": 2000, "omega": 3.0}],
        "capture": {"dt_seconds": 0.025, "duration_seconds": 4.0},
    }
    with tempfile.TemporaryDirectory() as tmp:
        out = args.output or os.path.join(tmp, "vortex")
        from_scene = il.run_scene(scene, drivers=drivers, out=out, visuals=False)
        print(f"run_scene: wrote {os.path.join(out, 'signature.sig.json')}")
        print("distance to the run_pipeline signature:", il.distance(sig, from_scene))
        print(json.dumps(il.distance_detail(sig, from_scene), indent=2))


if __name__ == "__main__":
    main()
