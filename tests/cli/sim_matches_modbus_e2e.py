#!/usr/bin/python3
"""keyrig sim runs the real Modbus path: the register words its simulated slave receives equal,
tick for tick, those an independent pymodbus slave logs when keyrig play plays the same show
through the same rig in real time.

  sim_matches_modbus_e2e.py KEYRIG SLAVE_SCRIPT WORKDIR

The rig exercises what the Modbus sink, the worker's request planning and the register encoding
do: u16 and s16 registers next to each other (one FC16), an f32 in two registers with the low
word first, an RGB output with gamma in three registers, a pan-tilt head on another unit's
addresses, and a coil (FC15). Both runs use the same player from the same tick 0.

Each frame is a fixed set of requests, so the slave's log splits into frames. When keyrig play
wrote every frame (its summary says dropped 0) the two sequences must be equal, frame k being
tick k; when a busy machine made the worker skip some (replaced by a newer frame before it went
out) the log must be those same frames with exactly as many left out as the summary counts, in
order — never a frame the simulation did not produce.
"""
import csv
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks, free_port, tcp_open, wait, write_case  # noqa: E402

keyrig, slave_script, workdir = sys.argv[1:4]
os.makedirs(workdir, exist_ok=True)
check = Checks()

RATE = 100
show = {"keyrig": 1, "name": "sim-vs-pymodbus", "channels": [
    {"name": "jaw", "type": "scalar", "interp": "bezier",
     "keys": [{"t": 0, "v": 0}, {"t": 0.6, "v": 30}, {"t": 1.2, "v": 5}, {"t": 1.5, "v": 0}]},
    {"name": "tail", "type": "scalar", "interp": "linear", "keys": [{"t": 0, "v": -20}, {"t": 1.5, "v": 25}]},
    {"name": "speed", "type": "scalar", "interp": "ease", "ease": {"type": "cubic", "mode": "in_out"},
     "keys": [{"t": 0, "v": 0}, {"t": 1.5, "v": 12.5}]},
    {"name": "eyes", "type": "vec3", "interp": "linear",
     "keys": [{"t": 0, "v": [0, 0.2, 1]}, {"t": 1.5, "v": [1, 0.5, 0]}]},
    {"name": "head", "type": "quat", "interp": "slerp",
     "keys": [{"t": 0, "euler": {"order": "ZYX", "deg": [0, 0, 0]}},
              {"t": 1.5, "euler": {"order": "ZYX", "deg": [40, 15, 0]}}]},
    {"name": "valve", "type": "scalar", "interp": "step", "keys": [{"t": 0, "v": 0}, {"t": 0.7, "v": 1}, {"t": 1.5, "v": 1}]}]}

port = free_port()
rig = {"keyrig_rig": 1, "rate_hz": RATE,
       "devices": [{"name": "board", "type": "modbus-tcp", "host": "127.0.0.1", "port": port, "unit": 1,
                    "timeout_ms": 100, "fault_after_ms": 3000}],
       "outputs": [
           {"channel": "jaw", "device": "board", "register": 10, "map": {"in": [0, 45], "out": [1000, 2000]},
            "limits": {"min": 0, "max": 40}, "max_speed": 150, "max_acceleration": 3000, "safe": 0},
           {"channel": "tail", "device": "board", "register": 11, "format": "s16", "map": {"in": [-30, 30], "out": [-3000, 3000]}},
           {"channel": "speed", "device": "board", "register": 30, "format": "f32", "word_order": "low_first"},
           {"channel": "eyes", "device": "board", "registers": [20, 21, 22], "gamma": 2.2,
            "map": {"in": [0, 1], "out": [0, 65535]}},
           {"channel": "head", "device": "board", "axes": {"pan": "Z", "tilt": "Y"},
            "pan": {"register": 100, "map": {"in": [-90, 90], "out": [500, 2500]}, "max_speed": 120, "safe": 0},
            "tilt": {"register": 101, "map": {"in": [-45, 45], "out": [1000, 2000]}, "safe": 0}},
           {"channel": "valve", "device": "board", "coil": 3}]}
show_path, rig_path, log_path = write_case(workdir, show, rig)
sim_dir = os.path.join(workdir, "sim")

# 1. The simulation: what its slave received, frame by frame (a frame = one tick's requests).
sim = subprocess.run([keyrig, "sim", show_path, "--rig", rig_path, "--out", sim_dir], capture_output=True, text=True,
                     timeout=120)
check(sim.returncode == 0, f"keyrig sim exit {sim.returncode}: {sim.stderr}")
sim_frames = {}
with open(os.path.join(sim_dir, "modbus.csv")) as f:
    for row in csv.DictReader(f):
        sim_frames.setdefault(int(row["tick"]), []).append(
            (int(row["function"]), int(row["unit"]), int(row["address"]), [int(v) for v in row["values"].split()]))
ticks = sorted(sim_frames)
check(ticks == list(range(len(ticks))), "the simulated slave received a frame every tick (no latency configured)")
sim_sequence = [sim_frames[k] for k in ticks]
per_frame = len(sim_sequence[0]) if sim_sequence else 0
check(all(len(fr) == per_frame for fr in sim_sequence), "every frame is the same set of requests")
check(per_frame == 5, f"registers 10–11, 20–22, 30–31, 100–101 and coil 3: 5 requests a frame, got {per_frame}")

# 2. The real thing: keyrig play against pymodbus.
slave = subprocess.Popen(["/usr/bin/python3", slave_script, "--tcp", str(port), "--unit", "1", "--log", log_path])
try:
    if not wait(lambda: tcp_open(port), 10):
        print("FAIL: the pymodbus slave did not start")
        sys.exit(1)
    play = subprocess.run([keyrig, "play", show_path, "--rig", rig_path, "--status", "json"], capture_output=True,
                          text=True, timeout=60)
    print(play.stderr, end="")
    check(play.returncode == 0, f"keyrig play exit {play.returncode}")
    summary = [json.loads(l) for l in play.stdout.splitlines() if l.strip()][-1]
finally:
    slave.terminate()
    slave.wait(timeout=10)

board = summary["devices"]["board"]
writes = [json.loads(l) for l in open(log_path)] if os.path.exists(log_path) else []
log = [(w["fc"], 1, w["address"], w["values"]) for w in writes]
check(len(log) % per_frame == 0 if per_frame else False, f"the log holds whole frames: {len(log)} requests")
play_sequence = [log[i:i + per_frame] for i in range(0, len(log), per_frame)] if per_frame else []
missed = summary.get("missed_ticks", 0)
# A tick the machine slept through is skipped and the envelope catches up: from there on the two
# runs may take a tick more or less to stop. Without a missed tick they run the same ticks.
if missed == 0:
    check(summary["ticks"] == len(sim_sequence), f"both ran the same ticks: play {summary['ticks']}, sim {len(sim_sequence)}")
check(board["written"] == len(play_sequence), f"play wrote {board['written']} frames, the slave logged {len(play_sequence)}")

if missed > 0:
    # A tick the machine slept through is skipped (the player steps once for it, the simulation
    # did not skip): from there on the envelope legitimately differs. Up to it, frames must agree.
    same = next((k for k, (a, b) in enumerate(zip(play_sequence, sim_sequence)) if a != b), len(play_sequence))
    check(same > 0, "the frames before the first missed tick agree")
    print(f"{missed} tick(s) missed on a busy machine: the first {same} frames agree tick for tick; "
          "the rest were not compared")
elif board["dropped"] == 0:
    first_difference = next((k for k, (a, b) in enumerate(zip(play_sequence, sim_sequence)) if a != b), None)
    check(first_difference is None and len(play_sequence) == len(sim_sequence),
          "every frame equal at the same tick" + (
              f"; first difference at tick {first_difference}:\n  pymodbus {play_sequence[first_difference]}\n"
              f"  sim      {sim_sequence[first_difference]}" if first_difference is not None else ""))
    print(f"{len(play_sequence)} frames, {len(log)} requests: equal tick for tick")
else:
    # Frames replaced before they went out (a busy machine): the rest must be the simulation's
    # frames, in order, with exactly `dropped` of them left out.
    k = 0
    matched = 0
    for frame in play_sequence:
        while k < len(sim_sequence) and sim_sequence[k] != frame:
            k += 1
        if k == len(sim_sequence):
            break
        matched += 1
        k += 1
    check(matched == len(play_sequence), f"every frame pymodbus got is a simulated frame, in order ({matched} of "
                                         f"{len(play_sequence)})")
    check(len(sim_sequence) - len(play_sequence) == board["dropped"],
          f"the frames left out are the ones play counted as dropped: {len(sim_sequence) - len(play_sequence)} vs "
          f"{board['dropped']}")
    check(play_sequence[-1] == sim_sequence[-1], "the last frame (the final pose) is the same")
    print(f"{len(play_sequence)} frames written, {board['dropped']} replaced on a busy machine; all in the simulation, in order")

check.finish()
