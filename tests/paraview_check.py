"""Opens a run's outputs with ParaView's own readers (pvpython) and checks what the README's
output table claims: each file opens, carries the arrays it names, and frame collections
(`*.vtk.series`) give ParaView times in seconds, the ones the collection lists.
Usage: pvpython paraview_check.py RUN_DIR [RUN_DIR ...]. Prints one line per failed check
and exits 1 if any failed. Run by tests/paraview_test.sh."""
import glob
import json
import os
import sys

from paraview import servermanager
from paraview.simple import OpenDataFile

failures = []
checks = 0


def check(ok, what):
    global checks
    checks += 1
    if not ok:
        failures.append(what)
        print("FAILED: " + what)


def arrays(reader, kind):
    info = reader.GetDataInformation().DataInformation
    attrs = info.GetPointDataInformation() if kind == "point" else info.GetCellDataInformation()
    return {attrs.GetArrayInformation(i).GetName() for i in range(attrs.GetNumberOfArrays())}


def opened(path):
    try:
        r = OpenDataFile(path)
    except Exception as e:  # ParaView raises when no reader claims the file
        check(False, f"{path}: ParaView cannot open it ({e})")
        return None
    check(r is not None, f"{path}: ParaView found no reader")
    if r is not None:
        r.UpdatePipeline()
    return r


def expect_arrays(path, kind, names, min_items=1):
    r = opened(path)
    if r is None:
        return
    info = r.GetDataInformation()
    count = info.GetNumberOfPoints() if kind == "point" else info.GetNumberOfCells()
    check(count >= min_items, f"{path}: {count} {kind}s")
    missing = set(names) - arrays(r, kind)
    check(not missing, f"{path}: no {kind} arrays {sorted(missing)} (has {sorted(arrays(r, kind))})")


def expect_series(path, point_arrays, min_steps=2):
    with open(path) as f:
        listed = [entry["time"] for entry in json.load(f)["files"]]
    r = opened(path)
    if r is None:
        return
    check(len(listed) >= min_steps, f"{path}: {len(listed)} frames listed")
    if len(listed) == 1:  # ParaView gives a single file no time steps: it only has to open
        check(r.GetDataInformation().GetNumberOfPoints() > 0, f"{path}: no points")
        return
    times = list(r.TimestepValues)
    check(len(times) == len(listed) and all(abs(a - b) < 1e-9 for a, b in zip(times, listed)),
          f"{path}: ParaView's times {times[:4]}... differ from the listed {listed[:4]}...")
    # Seconds, not frame numbers: the frames are under a second apart.
    check(len(times) < 2 or 0 < times[1] - times[0] < 1, f"{path}: times {times[:3]} are not seconds")
    middle = times[len(times) // 2]
    r.UpdatePipeline(middle)
    check(r.GetDataInformation().GetNumberOfPoints() > 0, f"{path}: no points at t = {middle}")
    missing = set(point_arrays) - arrays(r, "point")
    check(not missing, f"{path}: no point arrays {sorted(missing)} at t = {middle}")


for run in sys.argv[1:]:
    expect_arrays(os.path.join(run, "object.vtk"), "cell", [])
    expect_arrays(os.path.join(run, "sensors.vtk"), "cell", ["level", "size", "samples"])
    expect_arrays(os.path.join(run, "trajectories.vtk"), "point", ["velocity", "time"])
    attributes = ["tensor_magnitude", "dilatation", "shear_strain_rate", "vorticity",
                  "vector_magnitude", "orientation"]
    expect_arrays(os.path.join(run, "fields.vtk"), "cell",
                  ["velocity", "samples", "weight", "level", "sensor"] + attributes)
    # The README says Debian's ParaView has no VDB reader (Houdini, Blender, pyopenvdb do).
    try:
        vdb = OpenDataFile(os.path.join(run, "fields.vdb"))
    except Exception:
        vdb = None
    check(vdb is None, f"{run}/fields.vdb: ParaView opens it now; update the README's table")
    series = sorted(glob.glob(os.path.join(run, "particles_*", "*.vtk.series")))
    check(len(series) > 0, f"{run}: no particle frames (output.particles_vtk_fps)")
    for s in series:
        kind = os.path.basename(s).split(".")[0]
        wanted = {"fluid": ["velocity", "density", "pressure", "id"],
                  "boundary": [], "motion": ["velocity", "id"], "mesh": []}[kind]
        # Boundary particles are written once where they do not move.
        expect_series(s, wanted, 1 if kind == "boundary" else 2)

print(f"paraview_check: {checks - len(failures)} of {checks} checks passed "
      f"(ParaView {servermanager.vtkSMProxyManager.GetParaViewSourceVersion()})")
sys.exit(1 if failures else 0)
