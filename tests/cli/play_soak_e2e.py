#!/usr/bin/python3
"""The real-time soak (issue 10): the example show through the example rig at 1 kHz for MINUTES
minutes, its Modbus TCP board and RS-485 neck board at pymodbus slaves behind links this test
controls (tests/support/fault_links.py: a TCP proxy, a pty relay), both slaves killed every 30 s
and restarted a second later.

  play_soak_e2e.py KEYRIG SLAVE_SCRIPT EXAMPLES_DIR WORKDIR MINUTES

Checks: keyrig plays to the end (exit 0; each Modbus device may go 5 s without a frame before it
counts as lost, and never does); every tick is run or counted as slept through; per device,
published = ticks run and written + dropped = published; the TCP board reconnects after every
kill; both slaves receive writes again within 3 s of every restart; no tick's own work (wake-up
to frame published) comes near a timeout. The GPIO pins are simulated. Prints `soak:` lines.
"""
import json
import math
import os
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks, example_rig_on, free_port, tcp_open, wait  # noqa: E402
from fault_links import FaultClock, SlaveProcess, listening_socket, raw_pty, rtu_relay, saboteur, tcp_proxy  # noqa: E402

keyrig, slave_script, examples, workdir, minutes = sys.argv[1:6]
os.makedirs(workdir, exist_ok=True)
check = Checks()
RATE = 1000
seconds = float(minutes) * 60
show_path = os.path.join(examples, "animatronic-head.json")
show = json.load(open(show_path))
show_length = max(k["t"] for c in show["channels"] for k in c["keys"])
plays = math.ceil(seconds / show_length)
kills = [(t, t + 1.0, "killed") for t in range(30, int(plays * show_length) - 5, 30)]
clock = FaultClock(kills)

proxy_port = free_port()
tcp_at = {"port": free_port()}
keyrig_master, _keyrig_side, keyrig_tty = raw_pty()
slave_master, _slave_side, slave_tty = raw_pty()
rig = example_rig_on(examples, proxy_port, keyrig_tty)
for board in rig["devices"][:2]:
    board["fault_after_ms"] = 5000  # a kill is 1 s, the reconnect up to 1 s more
rig_path = os.path.join(workdir, "rig.json")
json.dump(rig, open(rig_path, "w"))
tcp_log, rtu_log = os.path.join(workdir, "tcp.log"), os.path.join(workdir, "rtu.log")
for log in (tcp_log, rtu_log):
    if os.path.exists(log):
        os.remove(log)


def tcp_args():
    tcp_at["port"] = free_port()
    return ["/usr/bin/python3", slave_script, "--tcp", str(tcp_at["port"]), "--unit", "1", "--log", tcp_log]


slaves = [SlaveProcess(tcp_args),
          SlaveProcess(lambda: ["/usr/bin/python3", slave_script, "--rtu", slave_tty, "--unit", "3", "--log", rtu_log])]
stop = threading.Event()
run = None
try:
    for s in slaves:
        s.start()
    check(wait(lambda: tcp_open(tcp_at["port"]), 10), "the TCP slave is up")
    time.sleep(0.7)  # the RTU slave has no readiness signal
    threading.Thread(target=tcp_proxy, args=(listening_socket(proxy_port), tcp_at, clock, stop), daemon=True).start()
    threading.Thread(target=rtu_relay, args=(keyrig_master, slave_master, clock, stop), daemon=True).start()
    threading.Thread(target=saboteur, args=(clock, slaves, stop), daemon=True).start()
    started = time.time()
    run = subprocess.run([keyrig, "play", show_path, "--rig", rig_path, "--rate", str(RATE), "--loop=" + str(plays),
                          "--status", "json", "--realtime"], capture_output=True, text=True, timeout=seconds + 300)
    print(run.stderr[-3000:], end="")
finally:
    stop.set()
    for s in slaves:
        s.kill()

check(run is not None and run.returncode == 0, f"exit code {run.returncode if run else None}, expected 0")
lines = [json.loads(l) for l in run.stdout.splitlines() if l.strip()] if run else []
summary = lines[-1] if lines else {}
check(summary.get("state") == "done" and summary.get("reason") == "show end",
      f"played to the end: {summary.get('state')} ({summary.get('reason')})")
ticks, missed = summary.get("ticks", 0), summary.get("missed_ticks", 0)
expected = round(plays * show_length * RATE)
check(expected <= ticks + missed <= expected + 10 * RATE, f"{plays} plays at {RATE} Hz: {ticks} + {missed} ticks")
print(f"soak: {plays} plays of {show_length} s at {RATE} Hz ({(time.time() - started) / 60:.1f} min), "
      f"{len(kills)} kills of both slaves; ticks {ticks} (+{missed} slept through), "
      f"work max {summary.get('work', {}).get('max_us')} us, lateness p99 {summary.get('lateness', {}).get('p99_us')} us")
for name in ("board", "neck_board"):
    d = summary.get("devices", {}).get(name, {})
    detail = d.get("detail", {})
    print(f"soak: {name}: published {detail.get('published')} = written {d.get('written')} + dropped "
          f"{d.get('dropped')} (" + ", ".join(f"{k[8:]} {v}" for k, v in detail.items() if k.startswith("dropped_")) +
          f"), reconnects {detail.get('reconnects')}")
    check(not d.get("lost", True) and d.get("losses", 1) == 0, f"{name}: never lost")
    check(detail.get("published") == ticks, f"{name}: a frame a tick: {detail.get('published')} for {ticks}")
    check(d.get("written", 0) + d.get("dropped", 0) == detail.get("published", -1),
          f"{name}: every frame accounted: written {d.get('written')} + dropped {d.get('dropped')}")
    check(d.get("written", 0) > 0, f"{name}: frames written")
check(summary.get("devices", {}).get("board", {}).get("detail", {}).get("reconnects", 0) >= len(kills),
      "the TCP board reconnects after every kill")
check(summary.get("work", {}).get("max_us", 10**9) < 250_000,
      f"no tick waited on a bus: the longest tick's own work {summary.get('work', {}).get('max_us')} µs")
for log, name in ((tcp_log, "board"), (rtu_log, "neck_board")):
    times = sorted(json.loads(l)["t"] - clock.t0 for l in open(log)) if os.path.exists(log) and clock.t0 else []
    for a, b, _ in kills:
        resumed = [t for t in times if b <= t < b + 3.0]
        check(len(resumed) > 0, f"{name}: writes resume within 3 s of the restart at {b:.0f} s")
check.finish()
