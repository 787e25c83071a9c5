#!/usr/bin/env bash
# The README's "open with ParaView" claims, checked with Debian's ParaView itself (pvpython,
# no display needed): one run per driver type (SPH fluid, a skinned humanoid, a rigid mesh on
# keyframes, trajectories replayed from a file written here in Python from
# docs/trajectory_format.md), each with particle frames, then tests/paraview_check.py opens
# every VTK file and frame collection. Usage: paraview_test.sh LANDSCAPE_BINARY OUTPUT_DIR.
# Exit 77 (skipped) without pvpython.
set -u
bin="$1"; out="$2"
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v pvpython > /dev/null; then
  echo "SKIPPED: no pvpython on PATH (scripts/setup.sh installs Debian's paraview)"
  exit 77
fi
rm -rf "$out"; mkdir -p "$out"
fail=0
run() {  # run NAME SCENE ARGS...
  local name="$1" scene="$2"; shift 2
  if ! "$bin" run "$scene" -o "$out/$name" -q "$@" > /dev/null 2> "$out/$name.err"; then
    echo "FAILED: run $name: $(cat "$out/$name.err")"; fail=1
  fi
}
run sph pour_cup --set capture/duration_seconds=0.5 --set output/particles_vtk_fps=10
run skinned sit_chair --set output/particles_vtk_fps=10
run rigid sweep_chair --set output/particles_vtk_fps=10

# A replay: 50 particles on a line, moving in +x past a box for 1 s, 40 frames.
/usr/bin/python3 - "$out/sweep.iltraj" <<'EOF'
import struct, sys, zlib
with open(sys.argv[1], "wb") as f:
    f.write(b"ILTRAJ\0\0" + struct.pack("<II", 1, 0))
    for k in range(41):
        t = 0.025 * k
        ids = list(range(50))
        pos = [(-0.6 + 1.2 * t, -0.25 + 0.01 * i, 0.1 + 0.004 * i) for i in ids]
        payload = struct.pack("<dI", t, len(ids)) + struct.pack(f"<{len(ids)}Q", *ids)
        payload += struct.pack(f"<{3 * len(ids)}f", *(c for p in pos for c in p))
        payload += struct.pack(f"<{3 * len(ids)}f", *(c for _ in ids for c in (1.2, 0, 0)))
        f.write(b"FRAM" + struct.pack("<I", len(payload)) + payload +
                struct.pack("<I", zlib.crc32(payload)))
EOF
cat > "$out/replay.json" <<'EOF'
{ "name": "replay_box",
  "object": { "mesh": "builtin:box", "transform": { "scale": 0.3 } },
  "interaction_space": { "min": [-0.7, -0.5, -0.5], "max": [0.7, 0.5, 0.5] },
  "drivers": [ { "type": "replay", "file": "sweep.iltraj" } ],
  "capture": { "dt_seconds": 0.025, "duration_seconds": 1.0 },
  "landscape": { "sensors": { "sample_distance": 0.05 } },
  "output": { "particles_vtk_fps": 10 } }
EOF
run replay "$out/replay.json"
[ "$fail" -eq 0 ] || exit 1
pvpython "$here/paraview_check.py" "$out/sph" "$out/skinned" "$out/rigid" "$out/replay" 2> "$out/pvpython.err"
status=$?
[ "$status" -eq 0 ] || cat "$out/pvpython.err"
exit "$status"
