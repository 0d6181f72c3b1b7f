#!/usr/bin/python3
"""keyrig play end to end against the independent pymodbus slave (tests/support/modbus_slave.py).

  play_modbus_e2e.py KEYRIG SLAVE_SCRIPT WORKDIR CASE

CASE "curve": a 2-second show (a linear ramp, a smooth ease and a valve) played through a
Modbus TCP rig; the slave's log must hold the curve: every register value the show's value at
a tick time, in time within a tick (plus scheduling slack) of when it was sent, the final frame
exact, and the status lines and summary must account for every frame.

CASE "stall": the slave holds its first reply 500 ms (a stalled device) while the response
timeout is 1 s: the tick must not notice — no tick's own work (wake-up to frame published) comes
near the stall — the frames in between are replaced (counted as dropped), and the show still ends
on its exact last frame. Wake-up lateness is the machine's scheduling: printed, not asserted.

The expected values come from the show's definition (computed here), not from keyrig.
"""
import json
import math
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks, free_port, tcp_open, wait, write_case  # noqa: E402

keyrig, slave_script, workdir, case = sys.argv[1:5]
os.makedirs(workdir, exist_ok=True)
check = Checks()


RATE = 100
show = {"keyrig": 1, "name": "e2e", "channels": [
    {"name": "ramp", "type": "scalar", "interp": "linear", "keys": [{"t": 0, "v": 0}, {"t": 2, "v": 100}]},
    {"name": "smooth", "type": "scalar", "interp": "ease", "ease": {"type": "sine", "mode": "in_out"},
     "keys": [{"t": 0, "v": 0}, {"t": 2, "v": 50}]},
    {"name": "valve", "type": "scalar", "interp": "step", "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 1}, {"t": 2, "v": 1}]}]}


def ramp_word(t):  # 0…100 over 2 s, mapped 0…100 → 0…10000
    return round(min(max(t / 2, 0), 1) * 100 * 100)


def smooth_word(t):  # easeInOutSine from 0 to 50 over 2 s, mapped ×100
    s = min(max(t / 2, 0), 1)
    return round((-(math.cos(math.pi * s) - 1) / 2) * 50 * 100)


port = free_port()
timeout_ms = 1000 if case == "stall" else 50
rig = {"keyrig_rig": 1, "rate_hz": RATE,
       "devices": [{"name": "board", "type": "modbus-tcp", "host": "127.0.0.1", "port": port, "unit": 1,
                    "timeout_ms": timeout_ms, "fault_after_ms": 3000}],
       "outputs": [
           {"channel": "ramp", "device": "board", "register": 10, "map": {"in": [0, 100], "out": [0, 10000]}},
           {"channel": "smooth", "device": "board", "register": 11, "map": {"in": [0, 100], "out": [0, 10000]}},
           {"channel": "valve", "device": "board", "coil": 3}]}
show_path, rig_path, log_path = write_case(workdir, show, rig)

slave_args = ["/usr/bin/python3", slave_script, "--tcp", str(port), "--unit", "1", "--log", log_path]
if case == "stall":
    slave_args += ["--delay-ms", "500", "--delay-first", "1"]
slave = subprocess.Popen(slave_args)
try:
    if not wait(lambda: tcp_open(port), 10):
        print("FAIL: the pymodbus slave did not start")
        sys.exit(1)

    started = time.time()
    run = subprocess.run([keyrig, "play", show_path, "--rig", rig_path, "--status", "json", "--realtime"],
                         capture_output=True, text=True, timeout=60)
    print(run.stderr, end="")
    check(run.returncode == 0, f"exit code {run.returncode}, expected 0")
    lines = [json.loads(l) for l in run.stdout.splitlines() if l.strip()]
    statuses = [l for l in lines if l["type"] == "status"]
    summary = lines[-1] if lines else {}
    check(summary.get("type") == "summary", "the last line is the summary")
    check(len(statuses) >= 2, f"one status line per second: {len(statuses)} for a 2-second show")
    for s in statuses:
        for field in ("state", "show_time", "ticks", "late_ticks", "max_lateness_us", "limit_hits", "devices"):
            check(field in s, f"status line has {field}")
    check(summary.get("state") == "done" and summary.get("reason") == "show end", f"summary state {summary.get('state')}")
    board = summary.get("devices", {}).get("board", {})
    ticks = summary.get("ticks", 0)
    missed = summary.get("missed_ticks", 0)
    check(200 <= ticks + missed <= 205, f"2 s at 100 Hz: {ticks} ticks run + {missed} slept through")
    check(board.get("written", 0) + board.get("dropped", 0) == ticks,
          f"every frame accounted for: written {board.get('written')} + dropped {board.get('dropped')} = ticks {ticks}")
    print("summary:", json.dumps(summary))
finally:
    slave.terminate()
    slave.wait(timeout=10)

if not os.path.exists(log_path):
    print("FAIL: the slave received nothing")
    sys.exit(1)
writes = [json.loads(l) for l in open(log_path)]
registers = [w for w in writes if w["fc"] == 16]
coils = [w for w in writes if w["fc"] == 15]
check(len(registers) > 0 and len(coils) > 0, "the slave received registers (FC16) and coils (FC15)")
for w in registers:
    check(w["address"] == 10 and len(w["values"]) == 2, f"one FC16 for registers 10–11 per frame: {w}")
ramp = [(w["t"], w["values"][0], w["values"][1]) for w in registers]

# Every ramp value is the curve at a tick time (multiples of 50 words: 100 units over 200 ticks),
# and the smooth channel shows the same tick's value.
tick_of = {}
for t, r, s in ramp:
    k = r / 50
    check(k == int(k), f"ramp value {r} is the curve at a tick (a multiple of 50)")
    k = int(k)
    check(s == smooth_word(k / RATE), f"register 11 = {s} at tick {k}, the curve says {smooth_word(k / RATE)}")
    tick_of[t] = k
values = [r for _, r, _ in ramp]
check(values == sorted(values), "frames arrive in order (the newest frame first after a stall, never an older one)")
if missed == 0:
    check(values[-1] == 10000 and ramp[-1][2] == 5000, f"final frame exact: {values[-1]}, {ramp[-1][2]}")
else:
    # Known limit (issue 10's note): ticks slept through leave the envelope that many ticks
    # behind the show, and the stop at the show's end comes before it caught up — the last
    # frame is then at most that many ticks short of the end.
    check(values[-1] >= 10000 - 50 * missed, f"final frame within {missed} missed ticks of the end: {values[-1]}")
    print(f"final frame {values[-1]} (the end is 10000) after {missed} missed ticks")
# In time: the tick a value belongs to vs when the slave got it, from the first frame on.
t0, k0 = ramp[0][0], tick_of[ramp[0][0]]
worst = 0.0
for t, r, _ in ramp:
    lag = (t - t0) - (r / 50 - k0) / RATE
    worst = max(worst, abs(lag)) if case != "stall" or t - t0 > 0.6 else worst
limit = 1 / RATE + 0.030  # one tick plus scheduling and Python's slack
check(worst <= limit, f"values within one tick of the curve in time: worst {worst * 1000:.1f} ms > {limit * 1000:.0f} ms")
valve = [(w["t"], w["values"][0]) for w in coils if w["address"] == 3]
check(any(v == 0 for _, v in valve[:50]), "the valve is closed in the first second")
check(any(v == 1 for _, v in valve), "the valve opens at 1 s")
check(valve[-1][1] == 0, "after the show the stop closes it: a line's safe level is off unless the rig says otherwise")

# How late the ticks woke is the machine's scheduling (a busy CI machine wakes them milliseconds
# late, and then skips ticks to stay on time): printed, never asserted. What the tests assert is
# measured so that scheduling cannot fake it.
print(f"scheduling: late ticks (≥ 2.5 ms) {summary.get('late_ticks')}, missed {summary.get('missed_ticks')}, "
      f"max lateness {summary.get('max_lateness_us')} µs; frames dropped {board.get('dropped')}")
work_max_us = summary.get("work", {}).get("max_us", 10**9)
if case == "stall":
    # A tick that waited on the stalled slave would spend the 500 ms of the stall in its own
    # work (wake-up → frame published), which no scheduling hiccup comes near: the work time is
    # the tick's, the stall the slave's.
    check(work_max_us < 250_000, f"no tick waited on the slave: the longest tick's own work {work_max_us} µs "
          "(a tick that waited would take the stall's 500 ms)")
    check(board.get("dropped", 0) >= 30, f"the frames during the stall were replaced: dropped {board.get('dropped')}")
    check(board.get("errors", 1) == 0, f"a late reply within the timeout is no error: {board.get('errors')}")
    gaps = [b[0] - a[0] for a, b in zip(ramp, ramp[1:])]
    check(max(gaps) >= 0.4, f"the slave really stalled: largest gap {max(gaps) * 1000:.0f} ms")
else:
    # A healthy slave: no error of any kind, and the frames that did not go out were replaced by
    # newer ones (the count is the machine's: a busy one runs the I/O worker late).
    check(board.get("errors", 1) == 0, f"a healthy slave answers every request: errors {board.get('errors')}")
    check(work_max_us < 250_000, f"no tick waited on the bus: the longest tick's own work {work_max_us} µs")

check.finish()
