"""Python drivers: the protocol, zero copy, the C++ twin, scene-file types, errors."""

import json

import numpy as np
import pytest

import interaction_landscapes as il
from interaction_landscapes import _core
from vortex_driver import Vortex, vortex_factory

SETTINGS = {"interaction_space": {"margin": 1.5},
            "capture": {"dt_seconds": 0.025, "duration_seconds": 2.0}}


def run(driver, **kw):
    return il.run_pipeline("builtin:chair", driver, settings=SETTINGS, seed=1, **kw)


def test_arrays_of_the_native_layout_are_read_in_place():
    v = Vortex(count=100)
    view = _core._inspect_view(v)
    assert view["converted"] == (False, False, False)
    assert view["ids_address"] == v.ids.ctypes.data
    assert view["positions_address"] == v.positions.ctypes.data
    assert view["velocities_address"] == v.velocities.ctypes.data
    assert view["size"] == 100 and view["kind"] == "Vortex" and not view["finished"]


def test_other_layouts_are_converted_once():
    v = Vortex(count=100)
    v.ids = v.ids.astype(np.int64)
    v.positions = v.positions.astype(np.float64)
    v.velocities = np.asfortranarray(v.velocities)
    view = _core._inspect_view(v)
    assert view["converted"] == (True, True, True)
    assert view["positions_address"] != v.positions.ctypes.data
    v.positions = v.positions.tolist()  # lists work too
    assert _core._inspect_view(v)["converted"][1]


def test_bad_arrays_are_errors_naming_the_driver():
    v = Vortex(count=10)
    v.positions = v.positions[:, :2]
    with pytest.raises(il.DataError, match=r"Python driver 'Vortex': positions must have shape "
                                           r"\(n, 3\) with n = len\(ids\) = 10, got \(10, 2\)"):
        _core._inspect_view(v)
    v = Vortex(count=10)
    v.ids = np.arange(-1, 9)
    with pytest.raises(il.DataError, match="ids must not be negative"):
        _core._inspect_view(v)
    v.ids = np.zeros(10, dtype=np.float32)
    with pytest.raises(il.DataError, match="ids must be integers"):
        _core._inspect_view(v)

    class NoIds:
        positions = velocities = np.zeros((0, 3), np.float32)

        def advance(self, dt):
            pass

    with pytest.raises(TypeError, match="it has no 'ids'"):
        run(NoIds())


def test_python_and_cpp_drivers_give_the_same_signature():
    py = Vortex(seed=1)
    cpp = _core._ReferenceDriver(py.ids, py.positions)
    a, b = run(py), run(cpp)
    assert np.array_equal(a.histograms, b.histograms)
    assert a.stats == b.stats and a.stats["particles"] > 2000  # re-entered particles
    assert a.name == "Vortex" and b.name == "vortex"  # the kind by default
    # A native driver runs once: a capture starts at t = 0.
    with pytest.raises(il.ConfigError, match="vortex driver is at t = 2.0"):
        run(cpp)


def test_drivers_that_rebind_their_arrays_are_kept_alive():
    class Rebinding(Vortex):
        def advance(self, dt):
            # New arrays every step; the old ones lose their last Python reference here
            # while the pipeline still holds the view of the previous step.
            self.positions, self.velocities = self.positions.copy(), self.velocities.copy()
            self.ids = self.ids.copy()
            super().advance(dt)

    assert np.array_equal(run(Rebinding(seed=2)).histograms, run(Vortex(seed=2)).histograms)


def test_arrays_made_on_each_read_live_as_long_as_the_view():
    class Computed:
        """Arrays built anew at every read: the adaptor's reference is their only one."""
        kind = "computed"

        def __init__(self):
            self.inner = Vortex(seed=3)

        def advance(self, dt):
            self.inner.advance(dt)

        @property
        def ids(self):
            return self.inner.ids.copy()

        @property
        def positions(self):
            return self.inner.positions.copy()

        @property
        def velocities(self):
            return np.array(self.inner.velocities, order="C")

    sig = run(Computed())
    assert sig.name == "computed"
    assert np.array_equal(sig.histograms, run(Vortex(seed=3)).histograms)


def test_finished_ends_the_capture():
    class Short(Vortex):
        steps = 0

        def advance(self, dt):
            super().advance(dt)
            self.steps += 1

        def finished(self):
            return self.steps >= 10

    assert run(Short(count=500)).stats["frames"] == 11
    done = Vortex(count=500)
    done.finished = True  # an attribute works too
    assert run(done).stats["frames"] == 1


def test_driver_errors_propagate():
    class Boom(Exception):
        pass

    class Failing(Vortex):
        def advance(self, dt):
            raise Boom("step")

    with pytest.raises(Boom):
        run(Failing(count=10))

    class Nan(Vortex):
        def advance(self, dt):
            super().advance(dt)
            self.positions[3] = np.nan

    with pytest.raises(il.RuntimeFailure, match=r"recorder: particle 3 has a non-finite position"):
        run(Nan(count=10))


def test_object_as_arrays_and_settings_from_a_scene(tmp_path):
    contexts = []

    def factory(settings, context):
        contexts.append((settings, context))
        return vortex_factory(settings, context)

    drivers = il.DriverRegistry()
    assert drivers.add("vortex", factory) is drivers
    assert "vortex" in drivers and drivers.types == ["vortex"]
    scene = {"name": "vortex_chair", "seed": 5,
             "object": {"mesh": "builtin:chair", "transform": {"scale": 1.5}},
             "drivers": [{"type": "vortex", "particle_count": 1500, "omega": 2.5}], **SETTINGS}
    file = tmp_path / "vortex.json"
    file.write_text(json.dumps(scene))
    from_scene = il.run_scene(file, drivers=drivers, out=tmp_path / "out", visuals=False)
    (settings, context), = contexts
    assert settings == {"particle_count": 1500, "omega": 2.5}
    assert context.where == f"{file}: /drivers/0" and context.frames_dir == ""
    assert context.seed == il.driver_seed(5, 0) != il.driver_seed(5, 1)
    vertices, triangles = context.object
    assert vertices.dtype == np.float32 and vertices.shape[1] == 3 and triangles.shape[1] == 3
    # The same driver through run_pipeline, with the scene's settings, seed and placed object.
    by_hand = il.run_pipeline(context.object, vortex_factory(settings, context), settings=file,
                              name="vortex_chair", seed=5)
    assert np.array_equal(by_hand.histograms, from_scene.histograms)
    assert by_hand.hash != from_scene.hash  # the scene's hash covers the scene file
    assert il.Signature.load(tmp_path / "out" / "signature.sig") == from_scene


def test_registry_and_factory_errors(sweep_scene_dict):
    drivers = il.DriverRegistry()
    with pytest.raises(il.ConfigError, match="driver registry: 'rigid' is a built-in driver type"):
        drivers.add("rigid", vortex_factory)
    drivers.add("vortex", vortex_factory)
    with pytest.raises(il.ConfigError, match="'vortex' is already registered"):
        drivers.add("vortex", vortex_factory)
    with pytest.raises(TypeError, match="not callable"):
        drivers.add("other", 3)

    class Bad(Exception):
        pass

    def failing(settings, context):
        raise Bad(context.where)

    drivers.add("failing", failing)
    scene = dict(sweep_scene_dict, drivers=[{"type": "failing", "speed": 1}])
    with pytest.raises(Bad, match="<dict>: /drivers/0"):
        il.run_scene(scene, drivers=drivers)
    drivers.add("nothing", lambda settings, context: None)
    scene = dict(sweep_scene_dict, drivers=[{"type": "nothing"}])
    with pytest.raises(il.ConfigError, match="driver type 'nothing' built no driver"):
        il.run_scene(scene, drivers=drivers)


def test_settings_are_checked_as_scene_keys():
    with pytest.raises(il.ConfigError, match="settings: /capture/dt_seconds must be a number"):
        run_with({"capture": {"dt_seconds": "fast"}})
    with pytest.raises(il.ConfigError, match="settings: /drivers: unknown key"):
        run_with({"drivers": []})
    with pytest.raises(il.DataError, match="object arrays"):
        il.run_pipeline((np.zeros((3, 3)), [[0, 1, 2]]), Vortex(count=10))


def run_with(settings):
    return il.run_pipeline("builtin:chair", Vortex(count=10), settings=settings)
