#!/usr/bin/python3
"""Runs the bare-metal player image under qemu and checks what it prints against the host.

The image plays a show through its rig from `keyrig compile --rig` tables, in Q16.16. Checked:

1. Word for word, tick by tick, against `keyrig sim --numeric fixed` on the same show and rig:
   every register of every axis (what the image's device holds) equals what keyrig sim's
   simulated Modbus slave holds after that tick (rebuilt from its modbus.csv), every GPIO line
   (read back from the board's pin where it has one) equals the level in keyrig sim's trace, each
   axis's envelope output equals the trace's, the tick count, the final state and every axis's
   limit counters are the same.
2. Samples: every track's raw words at each printed show time equal
   `keyrig sample --numeric fixed --raw` there.
3. Against the rig file itself (not our code): every axis stays within its limits and its
   max_speed; an axis whose envelope never needed a forced stop also keeps max_acceleration; every
   register word is the rig's map of the envelope's output (RGB: of output^gamma), within the
   rounding of fixed point.

  compare_with_sim.py [--no-fits] KEYRIG SHOW RIG -- EMULATOR... IMAGE
"""
import csv
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sep = sys.argv.index("--")
args = sys.argv[1:sep]
# --no-fits: the image's tables were compiled without fits; the host samples without them too.
no_fits = ["--no-fits"] if "--no-fits" in args else []
keyrig, show, rig = [a for a in args if a != "--no-fits"]
emulator = sys.argv[sep + 1:]
failures = 0
ONE = 65536.0


def fail(message):
    global failures
    failures += 1
    if failures <= 40:
        print("FAIL:", message)


run = subprocess.run(emulator, capture_output=True, text=True, timeout=300)
out = (run.stdout + run.stderr).splitlines()
print("\n".join(out[:2] + ["…"] + out[-3:]))
if run.returncode != 0:
    print(f"FAIL: the image exited {run.returncode}")
    sys.exit(1)
columns = next((l.split(",")[1:] for l in out if l.startswith("columns,")), None)
ticks = [l.split(",") for l in out if l.startswith("tick,")]
samples = [l.split(",")[1:] for l in out if l.startswith("sample,")]
limits = {l.split(",")[1]: [int(x) for x in l.split(",")[2:]] for l in out if l.startswith("limits,")}
end = next((l.split(",")[1:] for l in out if l.startswith("end,")), None)
if columns is None or end is None or len(ticks) < 100 or len(samples) < 10 or any(l.startswith("FAIL") for l in out):
    print(f"FAIL: columns {columns is not None}, {len(ticks)} ticks, {len(samples)} sample rows, end {end}")
    sys.exit(1)
register_cols = [i for i, c in enumerate(columns) if not c.startswith(("line/", "coil/", "position/"))]
line_cols = [i for i, c in enumerate(columns) if c.startswith("line/")]
position_cols = [i for i, c in enumerate(columns) if c.startswith("position/")]
axis_names = [columns[i][len("position/"):] for i in position_cols]
image = {int(t[1]): {"state": t[2], "show_us": int(t[3]), "values": [int(x) for x in t[4:]]} for t in ticks}

# 1. keyrig sim --numeric fixed, tick by tick.
with tempfile.TemporaryDirectory() as out_dir:
    sim = subprocess.run([keyrig, "sim", show, "--rig", rig, "--numeric", "fixed", "--out", out_dir] + no_fits,
                         capture_output=True, text=True)
    if sim.returncode != 0:
        print("FAIL: keyrig sim:", sim.stdout, sim.stderr)
        sys.exit(1)
    writes = {}
    with open(Path(out_dir) / "modbus.csv", newline="") as f:
        for r in csv.DictReader(f):
            if r["function"] == "16":
                writes.setdefault(int(r["tick"]), []).append(
                    (r["device"], int(r["unit"]), int(r["address"]), [int(v) for v in r["values"].split()]))
    trace = {}
    with open(Path(out_dir) / "trace.csv", newline="") as f:
        for r in csv.DictReader(f):
            trace.setdefault(int(r["tick"]), []).append(r)

sim_ticks = sorted(trace)
if len(sim_ticks) != len(image):
    fail(f"keyrig sim ran {len(sim_ticks)} ticks, the image {len(image)}")
m = re.search(r"keyrig sim: \d+ ticks .*?, (\w+) \(([^)]*)\)", sim.stdout)
if not m or [m.group(1), m.group(2)] != end[:2]:
    fail(f"final state: image {end[:2]}, keyrig sim {m.groups() if m else sim.stdout}")

held = {}
compared_words = compared_lines = 0
for k in sim_ticks:
    for device, unit, address, values in writes.get(k, []):
        for i, v in enumerate(values):
            held[(device, unit, address + i)] = v
    if k not in image:
        fail(f"tick {k}: not in the image's output")
        continue
    row = image[k]
    if row["state"] != trace[k][0]["state"]:
        fail(f"tick {k}: state {row['state']}, keyrig sim {trace[k][0]['state']}")
    for i in register_cols:
        device, unit, address = columns[i].split("/")
        want = held.get((device, int(unit), int(address)), -1)
        compared_words += 1
        if row["values"][i] != want:
            fail(f"tick {k}: {columns[i]} is {row['values'][i]} in the image, {want} in keyrig sim's slave")
    digital_rows = trace[k][len(position_cols):]
    for n, i in enumerate(line_cols):
        compared_lines += 1
        if n >= len(digital_rows) or row["values"][i] != int(digital_rows[n]["device"]):
            fail(f"tick {k}: {columns[i]} is {row['values'][i]} in the image, keyrig sim "
                 f"{digital_rows[n]['device'] if n < len(digital_rows) else 'has none'}")
    for n, i in enumerate(position_cols):
        sim_raw = round(float(trace[k][n]["envelope"]) * ONE)
        if trace[k][n]["output"] != axis_names[n] or row["values"][i] != sim_raw:
            fail(f"tick {k}: {axis_names[n]} envelope {row['values'][i]} (raw), keyrig sim {trace[k][n]['output']} "
                 f"{sim_raw}")
for name, counts in limits.items():
    m = re.search(re.escape(name) + r": limits clamped (\d+), speed (\d+), acceleration (\d+), forced stops (\d+)",
                  sim.stdout)
    host = [int(g) for g in m.groups()] if m else [0, 0, 0, 0]
    if counts != host:
        fail(f"{name}: counters (clamped, speed, acceleration, forced stops) image {counts}, keyrig sim {host}")

# 2. Samples, word for word.
times = [int(s[0]) for s in samples]
host = subprocess.run([keyrig, "sample", show, "--numeric", "fixed", "--raw"] + no_fits +
                      ["--at", ",".join(f"{t / 1e6:.6f}" for t in times)], capture_output=True, text=True, check=True)
host_rows = [l.split(",") for l in host.stdout.splitlines()[1:]]
if len(host_rows) != len(samples):
    fail(f"{len(samples)} sample rows from the image, {len(host_rows)} from keyrig sample")
for s, h in zip(samples, host_rows):
    if [int(x) for x in s[1:]] != [int(x) for x in h[1:]]:
        fail(f"samples at {s[0]} µs:\n  image {s[1:]}\n  host  {h[1:]}")

# 3. Against the rig file.
spec = json.loads(Path(rig).read_text())
dt = 1.0 / spec.get("rate_hz", 100)
slack = 4 / ONE  # a few Q16.16 roundings
axis_specs = []  # (name, settings, gamma or None, register column)
for o in spec["outputs"]:
    if "axes" in o:
        axis_specs += [(o["channel"] + ".pan", o["pan"], None), (o["channel"] + ".tilt", o["tilt"], None)]
    elif "registers" in o:
        axis_specs += [(o["channel"] + "." + c, o, o.get("gamma", 1.0)) for c in "rgb"]
    elif "register" in o:
        axis_specs.append((o["channel"], o, None))
if [a[0] for a in axis_specs] != axis_names:
    fail(f"axes: the rig file has {[a[0] for a in axis_specs]}, the image {axis_names}")
for n, (name, settings, gamma) in enumerate(axis_specs):
    x = [image[k]["values"][position_cols[n]] / ONE for k in sorted(image)]
    word = [image[k]["values"][register_cols[n]] for k in sorted(image)]
    lim = settings.get("limits", {})
    low, high = lim.get("min", -1e9), lim.get("max", 1e9)
    if gamma is not None:
        low, high = max(low, 0.0), min(high, 1.0)
    vmax, amax = settings.get("max_speed", 0), settings.get("max_acceleration", 0)
    (in0, in1), (out0, out1) = settings["map"]["in"], settings["map"]["out"]
    forced = limits.get(name, [0, 0, 0, 0])[3]
    for i, v in enumerate(x):
        if not low - slack <= v <= high + slack:
            fail(f"{name} tick {i}: {v:.5f} outside [{low}, {high}]")
        if vmax and i >= 1 and abs(v - x[i - 1]) > vmax * dt * 1.001 + slack:
            fail(f"{name} tick {i}: moved {v - x[i - 1]:.5f} in a tick, more than max_speed {vmax}·dt")
        if amax and not forced and i >= 2 and abs(v - 2 * x[i - 1] + x[i - 2]) > amax * dt * dt * 1.001 + slack:
            fail(f"{name} tick {i}: speed changed {(v - 2 * x[i - 1] + x[i - 2]) / dt:.4f}/s in a tick, "
                 f"more than max_acceleration {amax}·dt")
        level = v if gamma is None else min(max(v, 0.0), 1.0) ** gamma
        expected = out0 + (level - in0) * (out1 - out0) / (in1 - in0)
        tolerance = 1 if gamma is None else 3  # Q16.16 and, for RGB, the gamma table's interpolation
        if word[i] >= 0 and abs(word[i] - expected) > tolerance + 0.5:
            fail(f"{name} tick {i}: word {word[i]}, the rig's map of {v:.5f} is {expected:.2f}")

print(f"{len(image)} ticks: {compared_words} register words and {compared_lines} line levels equal keyrig sim "
      f"--numeric fixed's; {len(samples)} sample rows equal keyrig sample's; {len(axis_specs)} axes checked against "
      f"the rig file; {failures} failure(s)")
sys.exit(1 if failures else 0)
