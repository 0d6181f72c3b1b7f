"""Small helpers shared by keyrig's end-to-end test scripts: a failure list that every check
adds to (the script exits 1 if it is not empty), free TCP ports, and waiting for readiness."""
import json
import os
import socket
import sys
import time


class Checks:
    def __init__(self):
        self.failures = []

    def __call__(self, condition, message):
        """Records a failure (and prints it) when `condition` is false; returns the condition."""
        if not condition:
            self.failures.append(message)
            print("FAIL:", message)
        return condition

    def finish(self):
        print("PASS" if not self.failures else f"{len(self.failures)} failure(s)")
        sys.exit(1 if self.failures else 0)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def tcp_open(port):
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) == 0


def wait(predicate, seconds):
    deadline = time.time() + seconds
    while time.time() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def write_case(workdir, show, rig):
    """Writes show.json and rig.json into workdir and clears a previous slave.log; returns the
    three paths (show, rig, slave log)."""
    paths = [os.path.join(workdir, name) for name in ("show.json", "rig.json", "slave.log")]
    for path, document in zip(paths, (show, rig)):
        with open(path, "w") as f:
            json.dump(document, f)
    if os.path.exists(paths[2]):
        os.remove(paths[2])
    return paths


def example_rig_on(examples, tcp_port, rtu_port):
    """examples/animatronic-head.rig.json with its Modbus TCP board at 127.0.0.1:tcp_port, its
    RS-485 neck board on the serial device rtu_port, its GPIO pins simulated and its buttons
    left out (nothing would press them)."""
    with open(os.path.join(examples, "animatronic-head.rig.json")) as f:
        rig = json.load(f)
    rig["devices"][0]["port"] = tcp_port
    rig["devices"][1]["port"] = rtu_port
    rig["devices"][2] = {"name": "pins", "type": "sim", "on_fault": "continue"}
    del rig["inputs"]
    return rig
