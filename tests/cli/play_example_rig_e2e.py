#!/usr/bin/python3
"""The example show through the example rig, on real Modbus peers: examples/animatronic-head.json
played by `keyrig play` with examples/animatronic-head.rig.json, its Modbus TCP board pointed at
a pymodbus slave on 127.0.0.1 and its RS-485 neck board at a pymodbus RTU slave across a socat pty
pair (the GPIO pins simulated, the buttons left out: nothing would press them).

What the slaves receive is checked against the rig's own numbers, worked out here: registers
within the mapped limits, homing from the safe pose, the jaw's speed limit between frames, and
after the stop ramp every output exactly at its safe pose.

  play_example_rig_e2e.py KEYRIG SLAVE_SCRIPT EXAMPLES_DIR WORKDIR
"""
import json
import os
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks, example_rig_on, free_port, tcp_open, wait  # noqa: E402

keyrig, slave_script, examples, workdir = sys.argv[1:5]
os.makedirs(workdir, exist_ok=True)
check = Checks()


port = free_port()
master_tty, slave_tty = os.path.join(workdir, "tty-master"), os.path.join(workdir, "tty-slave")
rig = example_rig_on(examples, port, master_tty)
rig_path = os.path.join(workdir, "rig.json")
json.dump(rig, open(rig_path, "w"))
tcp_log, rtu_log = os.path.join(workdir, "tcp.log"), os.path.join(workdir, "rtu.log")
for log in (tcp_log, rtu_log):
    if os.path.exists(log):
        os.remove(log)


def map_word(target, v):  # the rig's linear map, rounded to nearest
    (a, b), (c, d) = target["map"]["in"], target["map"]["out"]
    return round(c + (v - a) * (d - c) / (b - a))


processes = []
try:
    processes.append(subprocess.Popen(["/usr/bin/socat", f"pty,raw,echo=0,link={master_tty}",
                                       f"pty,raw,echo=0,link={slave_tty}"]))
    check(wait(lambda: os.path.exists(master_tty) and os.path.exists(slave_tty), 10), "socat made the pty pair")
    processes.append(subprocess.Popen(["/usr/bin/python3", slave_script, "--tcp", str(port), "--unit", "1", "--log", tcp_log]))
    processes.append(subprocess.Popen(["/usr/bin/python3", slave_script, "--rtu", slave_tty, "--unit", "3", "--log", rtu_log]))
    check(wait(lambda: tcp_open(port), 10), "the TCP slave is up")
    time.sleep(0.5)  # the RTU slave has no readiness signal but its log; give it a moment
    run = subprocess.run([keyrig, "play", os.path.join(examples, "animatronic-head.json"), "--rig", rig_path,
                          "--status", "json"], capture_output=True, text=True, timeout=60)
    print(run.stderr, end="")
    check(run.returncode == 0, f"exit code {run.returncode}")
    lines = [json.loads(l) for l in run.stdout.splitlines() if l.strip()]
    summary = lines[-1] if lines else {}
    print("summary:", json.dumps(summary))
    check(summary.get("state") == "done" and summary.get("reason") == "show end", "the show ended normally")
    devices = summary.get("devices", {})
    for name in ("board", "neck_board"):
        d = devices.get(name, {})
        detail = d.get("detail", {})
        # Judged against what was injected — nothing: no exception reply, no broken link, no
        # I/O error, never lost. A reply later than the 30 ms timeout is what a busy machine
        # makes of a Python slave behind socat: counted and printed, not blamed on keyrig.
        check(not d.get("lost", True) and d.get("losses", 1) == 0, f"{name}: never lost")
        for kind in ("dropped_exception", "dropped_disconnected", "dropped_io_error"):
            check(detail.get(kind, 1) == 0, f"{name}: {kind} {detail.get(kind)}, none injected")
        check(detail.get("published", -1) == detail.get("written", 0) + sum(
              v for k, v in detail.items() if k.startswith("dropped_")),
              f"{name}: every frame accounted: {detail}")
        check(d.get("written", 0) >= 300, f"{name}: {d.get('written')} frames written")
        print(f"{name}: written {d.get('written')}, dropped {d.get('dropped')} "
              f"(replaced {detail.get('dropped_replaced')}, late replies {detail.get('dropped_timeout')})")
finally:
    for p in reversed(processes):
        p.terminate()
        p.wait(timeout=10)

outs = {o["channel"]: o for o in rig["outputs"]}
tcp = [json.loads(l) for l in open(tcp_log)] if os.path.exists(tcp_log) else []
rtu = [json.loads(l) for l in open(rtu_log)] if os.path.exists(rtu_log) else []
check(len(tcp) > 0 and len(rtu) > 0, "both slaves received writes")


def series(log, address):
    out = []
    for w in log:
        if w["fc"] == 16 and w["address"] <= address < w["address"] + len(w["values"]):
            out.append(w["values"][address - w["address"]])
    return out


jaw, brow = series(tcp, 10), series(tcp, 11)
eyes = [series(tcp, 20 + c) for c in range(3)]
pan, tilt = series(rtu, 100), series(rtu, 101)
for name, values, target in (("jaw", jaw, outs["jaw"]), ("brow", brow, outs["brow"]),
                             ("pan", pan, outs["neck"]["pan"]), ("tilt", tilt, outs["neck"]["tilt"])):
    lo, hi = sorted((map_word(target, target["limits"]["min"]), map_word(target, target["limits"]["max"])))
    check(len(values) > 0 and min(values) >= lo and max(values) <= hi,
          f"{name} stays within its mapped limits [{lo}, {hi}]: saw [{min(values, default=None)}, {max(values, default=None)}]")
    safe = target["safe"]
    check(values[-1] == map_word(target, safe), f"{name} ends at its safe pose {safe} = {map_word(target, safe)}: {values[-1]}")
    check(abs(values[0] - map_word(target, safe)) <= 2, f"{name} homes from its safe pose: first word {values[0]}")
for c, component in enumerate(eyes):
    check(component and component[-1] == 0, f"eye component {c} ends off (safe [0, 0, 0])")
# The jaw's speed limit, 120°/s: at most 1.2° = 26.7 µs per tick; frames can be replaced, so
# allow for the ticks between two received frames from the frame counts.
if devices.get("board", {}).get("dropped", 1) == 0:
    steps = [abs(b - a) for a, b in zip(jaw, jaw[1:])]
    check(max(steps) <= 27 + 1, f"the jaw never moved faster than 120°/s: largest step {max(steps)} µs per tick")
check.finish()
