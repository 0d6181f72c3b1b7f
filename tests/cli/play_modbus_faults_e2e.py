#!/usr/bin/python3
"""keyrig play through a misbehaving Modbus bus, with every frame accounted for.

  play_modbus_faults_e2e.py KEYRIG SLAVE_SCRIPT WORKDIR (tcp|rtu)

A 17-second show (a ramp on register 10, a valve on coil 3) at 100 Hz goes to the independent
pymodbus slave (tests/support/modbus_slave.py) through a link this script controls, which
breaks it in turns, each fault followed by a healthy stretch:

  tcp: a proxy between keyrig and the slave's TCP port —
       replies held 500 ms (after keyrig's 300 ms timeout: late), replies replaced by random
       bytes (garbage), exception replies (ILLEGAL DATA ADDRESS) made by the proxy, connections
       left half-open (accepted, never answered, never closed), and the slave process killed
       twice and restarted (the proxy then refuses, as a host with no server would);
  rtu: a relay between two pseudo-terminals (keyrig on one, the slave on the other) —
       replies with one bit flipped (bad CRC), replies replaced by random bytes, replies
       swallowed (silence: the timeout), exception replies made by the relay, and the slave
       process killed twice and restarted on its pty.

Checks: keyrig exits 0 at the show's end (never lost: fault_after_ms 4 s); no tick waited on
the bus (the longest tick's own work, wake-up to frame published, stays far below every stall);
each device's status summary accounts for every frame: published = ticks run, written +
dropped = published, and the drops by cause match what was injected (timeouts, exceptions and
bad replies only in their windows' kind); after every fault the slave receives writes again
within the healthy stretch that follows, and every value it receives is the ramp at a tick.
The expected values come from the show's definition, not from keyrig.
"""
import json
import os
import random
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks, free_port, tcp_open, wait, write_case  # noqa: E402
from fault_links import (FaultClock, SlaveProcess, listening_socket, raw_pty, rtu_relay, saboteur,  # noqa: E402
                         tcp_proxy)

keyrig, slave_script, workdir, case = sys.argv[1:5]
os.makedirs(workdir, exist_ok=True)
check = Checks()
RATE = 100
LENGTH = 17.0

show = {"keyrig": 1, "name": "faults", "channels": [
    {"name": "ramp", "type": "scalar", "interp": "linear", "keys": [{"t": 0, "v": 0}, {"t": LENGTH, "v": 100}]},
    {"name": "valve", "type": "scalar", "interp": "step",
     "keys": [{"t": 0, "v": 0}, {"t": 8, "v": 1}, {"t": LENGTH, "v": 1}]}]}

# The schedule, in seconds from the first request the link sees: (from, to, fault).
if case == "tcp":
    SCHEDULE = [(1.5, 2.5, "late"), (4.0, 5.0, "garbage"), (6.5, 7.5, "exception"), (9.0, 10.0, "half_open"),
                (11.5, 12.3, "killed"), (13.8, 14.4, "killed")]
else:
    SCHEDULE = [(1.5, 2.5, "corrupt"), (4.0, 5.0, "garbage"), (6.5, 7.5, "exception"), (9.0, 10.0, "silent"),
                (11.5, 12.3, "killed"), (13.8, 14.4, "killed")]
HEALTHY_AFTER = 1.4  # each fault is followed by at least this long of a healthy link


clock = FaultClock(SCHEDULE)
injected = clock.injected  # fault kind → how many replies (or connections, or kills) it changed


random.seed(10)
slave = None
stop = threading.Event()
log_path = os.path.join(workdir, "slave.log")
device = {"name": "board", "timeout_ms": 300, "fault_after_ms": 4000, "on_fault": "stop"}
try:
    if case == "tcp":
        proxy_port = free_port()
        slave_at = {"port": free_port()}

        def tcp_slave_args():
            slave_at["port"] = free_port()
            return ["/usr/bin/python3", slave_script, "--tcp", str(slave_at["port"]), "--unit", "1", "--log", log_path]
        slave = SlaveProcess(tcp_slave_args)
        device.update({"type": "modbus-tcp", "host": "127.0.0.1", "port": proxy_port, "unit": 1})
        link = threading.Thread(target=tcp_proxy, args=(listening_socket(proxy_port), slave_at, clock, stop),
                                daemon=True)
        ready = lambda: tcp_open(slave_at["port"])  # noqa: E731
    else:
        keyrig_master, _keyrig_side, keyrig_tty = raw_pty()
        slave_master, _slave_side, slave_tty = raw_pty()
        slave = SlaveProcess(lambda: ["/usr/bin/python3", slave_script, "--rtu", slave_tty, "--unit", "3",
                                      "--log", log_path])
        device.update({"type": "modbus-rtu", "port": keyrig_tty, "baud": 115200, "unit": 3})
        link = threading.Thread(target=rtu_relay, args=(keyrig_master, slave_master, clock, stop), daemon=True)
        ready = lambda: (time.sleep(0.7), True)[1]  # noqa: E731  (the RTU slave has no readiness signal)
    rig = {"keyrig_rig": 1, "rate_hz": RATE, "devices": [device], "outputs": [
        {"channel": "ramp", "device": "board", "register": 10, "map": {"in": [0, 100], "out": [0, 10000]}},
        {"channel": "valve", "device": "board", "coil": 3}]}
    show_path, rig_path, log_path = write_case(workdir, show, rig)
    slave.start()
    check(wait(ready, 10), "the pymodbus slave is up")
    link.start()
    threading.Thread(target=saboteur, args=(clock, [slave], stop), daemon=True).start()
    run = subprocess.run([keyrig, "play", show_path, "--rig", rig_path, "--status", "json", "--realtime"],
                         capture_output=True, text=True, timeout=90)
    print(run.stderr, end="")
finally:
    stop.set()
    if slave:
        slave.kill()

check(run.returncode == 0, f"exit code {run.returncode}, expected 0 (the faults never made the device lost)")
lines = [json.loads(l) for l in run.stdout.splitlines() if l.strip()]
summary = lines[-1] if lines else {}
print("summary:", json.dumps(summary))
check(summary.get("type") == "summary" and summary.get("state") == "done" and summary.get("reason") == "show end",
      f"the show ended normally: {summary.get('state')} ({summary.get('reason')})")
board = summary.get("devices", {}).get("board", {})
detail = board.get("detail", {})
ticks, missed = summary.get("ticks", 0), summary.get("missed_ticks", 0)
print(f"injected: {json.dumps(injected)}")
print(f"faults-{case}: ticks {ticks} (+{missed} slept through), published {detail.get('published')}, "
      f"written {board.get('written')} + dropped {board.get('dropped')}; errors {board.get('errors')}; "
      f"drops: " + ", ".join(f"{k[8:]} {v}" for k, v in detail.items() if k.startswith("dropped_")) +
      f"; reconnects {detail.get('reconnects')}")
check(RATE * LENGTH <= ticks + missed <= RATE * LENGTH + 5, f"{LENGTH} s at {RATE} Hz: {ticks} + {missed} ticks")
check(detail.get("published") == ticks, f"one frame published per tick: {detail.get('published')} for {ticks}")
check(board.get("written", 0) + board.get("dropped", 0) == detail.get("published"),
      f"every frame accounted for: written {board.get('written')} + dropped {board.get('dropped')} "
      f"= published {detail.get('published')}")
check(detail.get("written") == board.get("written"), "the summary's written is the device's")
# Each kind of fault shows in its own count, and none that was not injected.
for kind in ([k for _, _, k in SCHEDULE]):
    check(injected.get(kind, 0) > 0, f"the {kind} fault was injected (it met requests)")
check(detail.get("dropped_timeout", 0) > 0, "replies late, garbled or missing cost frames as timeouts")
check(detail.get("dropped_exception", 0) > 0, "exception replies cost frames as exceptions")
check(detail.get("dropped_exception", 0) <= injected.get("exception", 0),
      f"no more exception drops ({detail.get('dropped_exception')}) than exception replies sent "
      f"({injected.get('exception', 0)})")
# A bad reply is an I/O error (bad data or CRC); over TCP a late reply met later is one too.
bad_replies = injected.get("garbage", 0) + injected.get("corrupt", 0) + injected.get("late", 0)
check(detail.get("dropped_io_error", 0) <= bad_replies,
      f"no more I/O-error drops ({detail.get('dropped_io_error')}) than bad replies sent ({bad_replies})")
if case == "tcp":
    check(detail.get("reconnects", 0) >= 2, f"a reconnect after each kill: {detail.get('reconnects')}")
    check(detail.get("dropped_disconnected", 0) > 0, "frames waiting for the link while the slave was down")
else:
    check(detail.get("dropped_io_error", 0) > 0, "bad CRCs and garbage cost frames as I/O errors")
work_max_us = summary.get("work", {}).get("max_us", 10**9)
check(work_max_us < 250_000, f"no tick waited on the bus: the longest tick's own work {work_max_us} µs "
      "(a tick that waited would take at least a timeout, 300 ms)")

writes = [json.loads(l) for l in open(log_path)] if os.path.exists(log_path) else []
registers = [(w["t"] - clock.t0, w["values"][0]) for w in writes if w["fc"] == 16 and clock.t0]
check(len(registers) > 200, f"the slave received the ramp: {len(registers)} writes")
for t, v in registers:
    if v % 1 or not 0 <= v <= 10000:
        check(False, f"register 10 = {v}: not the ramp at a tick")
values = [v for _, v in registers]
# After a reconnect a frame may be written twice (sent, the reply lost); never an older one.
check(all(b >= a for a, b in zip(values, values[1:])), "frames arrive in order: never an older one after a newer")
for a, b, kind in SCHEDULE:
    after = [t for t, _ in registers if b + 0.05 <= t < b + HEALTHY_AFTER]
    check(len(after) >= 5, f"writes resume after the {kind} fault ({a}–{b} s): {len(after)} in the next "
          f"{HEALTHY_AFTER} s")
# The ramp: 100 units over 17 s at 100 Hz is 10000 words over 1700 ticks, not a whole number of
# words a tick; every value is round(k · 10000 / 1700) for some tick k.
ramp_words = {round(k * 10000 / (RATE * LENGTH)) for k in range(int(RATE * LENGTH) + 1)}
check(all(v in ramp_words for v in values), "every value is the ramp at a tick")
if missed == 0:
    check(values and values[-1] == 10000, f"final frame exact: {values[-1] if values else None}")
check.finish()
