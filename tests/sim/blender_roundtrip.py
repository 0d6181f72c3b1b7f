#!/usr/bin/python3
"""Blender → keyrig round trip: Blender (headless, Debian's blender) builds F-curves of every
handle type and interpolation, sim/blender/keyrig_export.py exports them, and `keyrig sample`
must reproduce Blender's own fcurve.evaluate() at every tested frame within 1e-5 of each
curve's value range. Without Blender the test is SKIPPED (exit 77) and says why.

  blender_roundtrip.py KEYRIG WORKDIR
"""
import json
import os
import shutil
import subprocess
import sys

keyrig, workdir = sys.argv[1:3]
blender = shutil.which("blender")
if blender is None:
    print("SKIPPED: Blender is not installed (apt-get install blender; scripts/setup installs it)")
    sys.exit(77)
os.makedirs(workdir, exist_ok=True)
here = os.path.dirname(os.path.abspath(__file__))
run = subprocess.run([blender, "-b", "--factory-startup", "--python", os.path.join(here, "blender_make_curves.py"),
                      "--", workdir], capture_output=True, text=True, timeout=300)
lines = [l for l in run.stdout.splitlines() if "keyrig-blender" in l or "Error" in l or "Traceback" in l]
print("\n".join(lines))
if run.returncode != 0 or not os.path.exists(os.path.join(workdir, "expected.json")):
    print(run.stdout[-3000:], run.stderr[-3000:])
    print("FAIL: Blender did not export the curves")
    sys.exit(1)
expected = json.load(open(os.path.join(workdir, "expected.json")))
refused = "keyrig-blender: refused:" in run.stdout and "modifiers are not supported" in run.stdout
print(("ok  " if refused else "FAIL") + " an F-curve with a modifier is refused with a message naming the curve")
# The sound strip: the show's audio, relative to the show, starting where the strip starts.
exported = json.load(open(os.path.join(workdir, "show.json")))
# The strip starts at frame 13; show time 0 is the earliest key's frame (−5, before the start frame).
audio_ok = exported.get("audio") == {"file": "voice.wav", "offset": (13 - expected["origin"]) / 25}
print(("ok  " if audio_ok else "FAIL") + " the sound strip is the show's audio: %s" % exported.get("audio"))
checked = subprocess.run([keyrig, "check", os.path.join(workdir, "show.json")], capture_output=True, text=True)
audio_ok = audio_ok and checked.returncode == 0 and "voice.wav: ok: 1 s, 22050 Hz, 1 channel" in checked.stdout
print(("ok  " if audio_ok else "FAIL") + " keyrig check opens it: " + (checked.stdout + checked.stderr).strip().replace("\n", "; "))
fps, start = expected["fps"], expected["origin"]
times = [(f - start) / fps for f in expected["frames"]]
at = ",".join(repr(t) for t in times)


def sampled(show_file, what):
    """keyrig sample's rows (header first) for the show at every tested time."""
    run = subprocess.run([keyrig, "sample", os.path.join(workdir, show_file), "--at", at], capture_output=True, text=True)
    if run.returncode != 0:
        print(run.stderr)
        print(f"FAIL: keyrig sample refused {what}")
        sys.exit(1)
    return [l.split(",") for l in run.stdout.splitlines()]


rows = sampled("show.json", "the exported show")
header = rows[0]
# keyrig's own automatic handles (auto.json: the keys alone) against Blender's.
auto_rows = sampled("auto.json", "the automatic-handle show")
for i, name in enumerate(auto_rows[0]):
    if name != "t":
        header.append(name)
        for r, a in zip(rows[1:], auto_rows[1:]):
            r.append(a[i])
failures = 0
for name, blender_values in expected["curves"].items():
    column = header.index(name)
    ours = [float(r[column]) for r in rows[1:]]
    span = max(blender_values) - min(blender_values) or 1.0
    worst, worst_at = 0.0, 0
    for i, (b, k) in enumerate(zip(blender_values, ours)):
        if abs(b - k) > worst:
            worst, worst_at = abs(b - k), i
    ok = worst <= 1e-5 * span
    failures += not ok
    print(f"{'ok  ' if ok else 'FAIL'} {name:22} worst {worst / span:.2e} of its range {span:.4g}"
          + ("" if ok else f" at frame {expected['frames'][worst_at]}: Blender {blender_values[worst_at]:.6f}, keyrig {ours[worst_at]:.6f}"))
# The same show in keyrig's fixed point (Q16.16 values, as a microcontroller runs it): within
# 5e-5 of each curve's range (3e-5, the loader's sweep bound, plus Q16.16's rounding).
run = subprocess.run([keyrig, "sample", os.path.join(workdir, "show.json"), "--at", at, "--numeric", "fixed"],
                     capture_output=True, text=True)
if run.returncode != 0:
    print(run.stderr)
    print("FAIL: keyrig sample --numeric fixed refused the exported show")
    sys.exit(1)
fixed_rows = [l.split(",") for l in run.stdout.splitlines()]
fixed_worst = (0.0, "")
for name, blender_values in expected["curves"].items():
    if name not in fixed_rows[0] or name.startswith("rotation_quaternion"):
        continue  # keyrig's own-handle copies are in auto.json; quaternions are checked normalised below
    column = fixed_rows[0].index(name)
    span = max(blender_values) - min(blender_values) or 1.0
    worst = max(abs(b - float(r[column])) for b, r in zip(blender_values, fixed_rows[1:])) / span
    fixed_worst = max(fixed_worst, (worst, name))
ok = fixed_worst[0] <= 5e-5
failures += not ok
print(f"{'ok  ' if ok else 'FAIL'} fixed point (--numeric fixed): worst {fixed_worst[0]:.2e} of its range, "
      f"in {fixed_worst[1]}")
# The orientation channel: Blender's four component curves, normalised (what Blender shows).
components = [expected["curves"][f"rotation_quaternion.{a}"] for a in "wxyz"]
columns = [header.index(f"orientation.{a}") for a in "wxyz"]
worst = 0.0
for i in range(len(times)):
    q = [c[i] for c in components]
    n = sum(v * v for v in q) ** 0.5
    for a in range(4):
        worst = max(worst, abs(float(rows[1 + i][columns[a]]) - q[a] / n))
ok = worst <= 1e-5
failures += not ok
print(f"{'ok  ' if ok else 'FAIL'} orientation (normalised components) worst {worst:.2e}")
failures += not refused
failures += not audio_ok
print(f"{len(expected['curves'])} curves, {len(times)} frames each: {failures} failure(s)")
sys.exit(1 if failures else 0)
