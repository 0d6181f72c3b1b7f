#!/usr/bin/python3
"""The report in a real browser: headless Chromium (Debian's chromium) loads the report.html that
`keyrig sim` writes for the example show and rig, and must log no console message at all (the
report has no scripts; a message means a broken page), show every plot with non-empty lines, and
render a screenshot that is not blank (saved next to the test's output).

A control page with a deliberate console.error must be caught, so the check can fail.

  browser_check.py KEYRIG EXAMPLES_DIR WORKDIR
"""
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

keyrig, examples, workdir = sys.argv[1:4]
chromium = shutil.which("chromium") or "/usr/bin/chromium"
if not os.path.exists(chromium):
    print("FAIL: chromium is not installed (scripts/setup installs it)")
    sys.exit(1)
os.makedirs(workdir, exist_ok=True)
check = Checks()


def browse(url, profile, *extra):
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
             "--enable-logging=stderr", "--v=0"]
    shutil.rmtree(profile, ignore_errors=True)
    r = subprocess.run([chromium, *flags, *extra, url], capture_output=True, text=True, timeout=120)
    console = [l for l in r.stderr.splitlines() if ":CONSOLE" in l]
    return r, console


# The control: the detection of console messages works.
control = os.path.join(workdir, "control.html")
with open(control, "w") as f:
    f.write('<!DOCTYPE html><html><body><p>control</p><script>console.error("deliberate");</script></body></html>')
_, console = browse("file://" + control, os.path.join(workdir, "profile-control"), "--dump-dom")
check(any("deliberate" in l for l in console), "the control page's console.error was seen")

# The report of the example show.
out = os.path.join(workdir, "sim")
sim = subprocess.run([keyrig, "sim", os.path.join(examples, "animatronic-head.json"), "--rig",
                      os.path.join(examples, "animatronic-head.rig.json"), "--out", out], capture_output=True, text=True)
print(sim.stdout, end="")
check(sim.returncode == 0, f"keyrig sim exited {sim.returncode}: {sim.stderr}")
url = "file://" + os.path.join(out, "report.html")
r, console = browse(url, os.path.join(workdir, "profile-dom"), "--dump-dom")
check(r.returncode == 0, f"chromium --dump-dom exited {r.returncode}")
check(not console, "no console messages: " + " | ".join(console))
dom = r.stdout
plots = re.findall(r'<svg[^>]*class="plot[^"]*"[^>]*data-output="([^"]+)"', dom)
print("plots in the DOM:", ", ".join(plots))
for name in ("jaw", "brow", "eye_rgb.r", "eye_rgb.g", "eye_rgb.b", "neck.pan", "neck.tilt", "neck", "smile"):
    check(name in plots, f"a plot for {name}")
lines = re.findall(r'<polyline[^>]*points="([^"]*)"', dom)
check(len(lines) >= len(plots) and all(len(p.split()) >= 10 for p in lines), "every plotted line has points")
check("class=\"tracking\"" in dom, "the slow jaw servo's tracking spans are marked")
check('<table id="summary">' in dom, "the summary table is there")

# A screenshot, and that it is not blank.
shot = os.path.join(workdir, "report.png")
r, console = browse(url, os.path.join(workdir, "profile-shot"), f"--screenshot={shot}", "--window-size=1280,2400",
                    "--hide-scrollbars")
check(not console, "no console messages while rendering: " + " | ".join(console))
check(os.path.exists(shot) and os.path.getsize(shot) > 20000, "a screenshot was written")
if os.path.exists(shot):
    data = open(shot, "rb").read()
    width, height = struct.unpack(">II", data[16:24])
    chunks, pos = b"", 8
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        if kind == b"IDAT":
            chunks += data[pos + 8:pos + 8 + length]
        pos += 12 + length
    raw = zlib.decompress(chunks)
    colours = set(raw[i:i + 3] for i in range(0, min(len(raw), 4_000_000), 97))
    check(len(colours) > 20, f"the screenshot is not blank: {len(colours)} colours sampled")
    print(f"screenshot {shot}: {width}×{height}")
check.finish()
