#!/usr/bin/python3
"""Runs the bare-metal player image under qemu and checks what it prints against the host:

- every sample word is identical to `keyrig sample --numeric fixed --raw` at the same show times;
- the jaw's safety envelope (run every tick on the target, in Q16.16) keeps the rig's limits —
  position, speed and acceleration from the rig file — and follows the host player's envelope
  (`keyrig sim` on the rig, in double) within 0.05°, with as many limited ticks give or take 2
  and no forced stop where the host has none;
- the registers it read back: the servo pulse is the jaw map of the envelope's output
  (0…45° ↦ 1000…2000 µs, within 1 µs) and the line is on where smile ≥ 0.5.

  compare_with_sample.py KEYRIG SHOW RIG -- EMULATOR... IMAGE
"""
import csv
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sep = sys.argv.index("--")
keyrig, show, rig = sys.argv[1:sep]
emulator = sys.argv[sep + 1:]
failures = 0


def fail(message):
    global failures
    failures += 1
    print("FAIL:", message)


run = subprocess.run(emulator, capture_output=True, text=True, timeout=100)
out = (run.stdout + run.stderr).splitlines()
print("\n".join(out[:4] + ["…"] + out[-2:]))
if run.returncode != 0:
    print(f"FAIL: the image exited {run.returncode}")
    sys.exit(1)
rows = [l.split(",") for l in out if l and l[0].isdigit()]
envelope = [(int(f[1]), int(f[2]) / 65536.0) for f in (l.split(",") for l in out if l.startswith("envelope,"))]
counts = [l.split(",")[1:] for l in out if l.startswith("limits,")]
if len(rows) < 20 or len(envelope) < 500 or len(counts) != 1:
    print(f"FAIL: {len(rows)} sample rows, {len(envelope)} envelope lines, {len(counts)} counter lines from the image")
    sys.exit(1)

# 1. Samples, word for word.
times_us = [int(r[0]) for r in rows]
at = ",".join(f"{t / 1e6:.6f}" for t in times_us)
host = subprocess.run([keyrig, "sample", show, "--numeric", "fixed", "--raw", "--at", at,
                       "--channels", "jaw,brow,eye_rgb,neck,smile"],
                      capture_output=True, text=True, check=True).stdout.splitlines()
header, host_rows = host[0].split(","), [l.split(",") for l in host[1:]]
for image_row, host_row in zip(rows, host_rows):
    t = int(image_row[0])
    image_words = [int(x) for x in image_row[1:1 + len(header) - 1]]
    host_words = [int(x) for x in host_row[1:]]
    if image_words != host_words:
        fail(f"at {t} µs:\n  image {image_words}\n  host  {host_words}")
    jaw_out = int(image_row[-3]) / 65536.0
    servo, line = int(image_row[-2]), int(image_row[-1])
    if abs(servo - (1000 + jaw_out * 1000 / 45)) > 1:
        fail(f"at {t} µs: servo register {servo}, the map of the envelope's {jaw_out:.4f}° is "
             f"{1000 + jaw_out * 1000 / 45:.2f}")
    smile = host_words[-1] / 65536.0
    if line != (1 if smile >= 0.5 else 0):
        fail(f"at {t} µs: line {line} for smile {smile:.4f}")
if len(host_rows) != len(rows):
    fail("row counts differ")

# 2. The envelope against the rig's limits.
spec = json.loads(Path(rig).read_text())
jaw = next(o for o in spec["outputs"] if o["channel"] == "jaw")
low, high = jaw["limits"]["min"], jaw["limits"]["max"]
dt = 1.0 / spec["rate_hz"]
step_max = jaw["max_speed"] * dt
change_max = jaw["max_acceleration"] * dt * dt
slack = 3 / 65536.0  # Q16.16 rounding of a few operations
x = [v for _, v in envelope]
for k, (t, v) in enumerate(envelope):
    if not low - slack <= v <= high + slack:
        fail(f"at {t} µs: envelope {v:.4f}° outside [{low}, {high}]")
    if k >= 1 and abs(v - x[k - 1]) > step_max * 1.001 + slack:
        fail(f"at {t} µs: moved {v - x[k - 1]:.4f}° in a tick, more than {step_max:.4f}")
    if k >= 2 and abs(v - 2 * x[k - 1] + x[k - 2]) > change_max * 1.001 + slack:
        fail(f"at {t} µs: speed changed by {(v - 2 * x[k - 1] + x[k - 2]) / dt:.4f}°/s in a tick, "
             f"more than {change_max / dt:.4f}")

# 3. The envelope against the host player's (keyrig sim, double), tick by tick.
with tempfile.TemporaryDirectory() as out_dir:
    sim = subprocess.run([keyrig, "sim", show, "--rig", rig, "--out", out_dir],
                         capture_output=True, text=True, check=True)
    host_envelope = {}
    with open(Path(out_dir) / "trace.csv", newline="") as f:
        for r in csv.DictReader(f):
            if r["output"] == "jaw" and r["state"] == "playing":
                host_envelope[round(float(r["show_time_s"]) * 1e6)] = float(r["envelope"])
worst, compared = 0.0, 0
for t, v in envelope:
    if t in host_envelope:
        compared += 1
        worst = max(worst, abs(v - host_envelope[t]))
if compared < len(envelope) * 0.9:
    fail(f"only {compared} of {len(envelope)} ticks have a host envelope to compare with")
if worst > 0.05:
    fail(f"the envelope is {worst:.4f}° from the host player's (more than 0.05°)")
m = re.search(r"jaw: limits clamped (\d+), speed (\d+), acceleration (\d+), forced stops (\d+)", sim.stdout)
if not m:
    fail("no jaw counters in keyrig sim's summary:\n" + sim.stdout)
else:
    host_counts = [int(g) for g in m.groups()]
    image_counts = [int(c) for c in counts[0]]
    if any(abs(a - b) > 2 for a, b in zip(image_counts, host_counts)) or (image_counts[3] > 0) != (host_counts[3] > 0):
        fail(f"envelope counters (clamped, speed, acceleration, forced stops): image {image_counts}, host {host_counts}")
    print(f"envelope: {len(envelope)} ticks, within {worst:.5f}° of the host's over {compared}; "
          f"counters image {image_counts}, host {host_counts}")

print(f"{len(rows)} times compared, {failures} failure(s)")
sys.exit(1 if failures else 0)
