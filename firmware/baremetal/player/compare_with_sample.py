#!/usr/bin/python3
"""Runs the bare-metal player image under qemu and compares what it prints with
`keyrig sample --numeric fixed --raw` on the host at the same show times: every sample word
must be identical. Also checks the registers it read back: the servo pulse is the jaw's map
(0…45° ↦ 1000…2000 µs, within 1 µs of the exact value) and the line is on where smile ≥ 0.5.

  compare_with_sample.py KEYRIG SHOW -- EMULATOR... IMAGE
"""
import subprocess
import sys

sep = sys.argv.index("--")
keyrig, show = sys.argv[1:sep]
emulator = sys.argv[sep + 1:]

run = subprocess.run(emulator, capture_output=True, text=True, timeout=100)
out = (run.stdout + run.stderr).splitlines()
print("\n".join(out[:4] + ["…"] + out[-2:]))
if run.returncode != 0:
    print(f"FAIL: the image exited {run.returncode}")
    sys.exit(1)
rows = [l.split(",") for l in out if l and l[0].isdigit()]
if len(rows) < 20:
    print(f"FAIL: only {len(rows)} rows from the image")
    sys.exit(1)
times_us = [int(r[0]) for r in rows]
at = ",".join(f"{t / 1e6:.6f}" for t in times_us)
host = subprocess.run([keyrig, "sample", show, "--numeric", "fixed", "--raw", "--at", at,
                       "--channels", "jaw,brow,eye_rgb,neck,smile"],
                      capture_output=True, text=True, check=True).stdout.splitlines()
header, host_rows = host[0].split(","), [l.split(",") for l in host[1:]]
failures = 0
for image_row, host_row in zip(rows, host_rows):
    t = int(image_row[0])
    image_words = [int(x) for x in image_row[1:1 + len(header) - 1]]
    host_words = [int(x) for x in host_row[1:]]
    if image_words != host_words:
        failures += 1
        print(f"FAIL at {t} µs:\n  image {image_words}\n  host  {host_words}")
    jaw = host_words[0] / 65536.0
    servo, line = int(image_row[-2]), int(image_row[-1])
    if abs(servo - (1000 + jaw * 1000 / 45)) > 1:
        failures += 1
        print(f"FAIL at {t} µs: servo register {servo}, the map of jaw {jaw:.4f} is {1000 + jaw * 1000 / 45:.2f}")
    smile = host_words[-1] / 65536.0
    if line != (1 if smile >= 0.5 else 0):
        failures += 1
        print(f"FAIL at {t} µs: line {line} for smile {smile:.4f}")
if len(host_rows) != len(rows):
    failures += 1
    print("FAIL: row counts differ")
print(f"{len(rows)} times compared, {failures} failure(s)")
sys.exit(1 if failures else 0)
