#!/usr/bin/python3
"""Loading a show takes memory in proportion to the file, and a small multiple of it.

  loader_memory_test.py KEYRIG MAX_RATIO

Writes two shows near the 16 MiB limit — 560,000 linear keys, and 200,000 Bézier keys with
handles (more segments than get inverse tables) — and a one-key show, then runs
`keyrig sample SHOW --at 1` on each (which loads, validates, bounds and builds the whole show)
and reads each run's peak RSS from the kernel (wait4's count for that child, not a sample of it).
Checks, for each large show: (peak − the one-key show's peak) ≤ MAX_RATIO × file size, and the
sampled row is the value the show's keys give at t = 1 s (so the load did all its work).
MAX_RATIO 0 only prints the figures (sanitizer builds, whose shadow memory counts in RSS).
"""
import math
import os
import subprocess
import sys
import tempfile


def write_show(path, keys_per_channel, bezier):
    with open(path, "w") as f:
        f.write('{"keyrig": 1, "channels": [\n')
        for c in range(8):
            interp = "bezier" if bezier else "linear"
            f.write(f'{{"name": "c{c}", "type": "scalar", "interp": "{interp}", "keys": [\n')
            rows = []
            for k in range(keys_per_channel):
                t = k / 1000
                v = round(math.sin(k * 0.01 + c) * 50, 3)
                handles = ', "out": [0.0003, 1], "in": [-0.0003, -1]' if bezier else ""
                rows.append(f'{{"t": {t:.3f}, "v": {v}{handles}}}')
            f.write(",\n".join(rows))
            f.write("]}" + (",\n" if c < 7 else "\n"))
        f.write("]}\n")
    return os.path.getsize(path)


def peak_of(keyrig, show):
    """The run's peak RSS in bytes (wait4's rusage: this child's own) and its stdout."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        p = subprocess.Popen([keyrig, "sample", show, "--at", "1"], stdout=out, stderr=err)
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if p.returncode != 0:
            sys.exit(f"keyrig sample {show} exited {p.returncode}: {err.read()}")
        return usage.ru_maxrss * 1024, out.read()


def main():
    keyrig, max_ratio = sys.argv[1], float(sys.argv[2])
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        tiny = os.path.join(tmp, "tiny.json")
        with open(tiny, "w") as f:
            f.write('{"keyrig": 1, "channels": [{"name": "c0", "type": "scalar", "keys": [{"t": 0, "v": 0}]}]}\n')
        base, _ = peak_of(keyrig, tiny)
        shows = [("linear", 70000, False), ("bezier", 25000, True)]
        for name, per_channel, bezier in shows:
            path = os.path.join(tmp, name + ".json")
            size = write_show(path, per_channel, bezier)
            peak, out = peak_of(keyrig, path)
            ratio = (peak - base) / size
            print(f"loader-memory: {name}: {8 * per_channel} keys, file {size / 1e6:.1f} MB, peak RSS "
                  f"{peak / 1e6:.1f} MB ({base / 1e6:.1f} MB for a one-key show): {ratio:.1f} x the file")
            if max_ratio > 0 and ratio > max_ratio:
                failures.append(f"{name}: {ratio:.1f} x the file's size, more than {max_ratio}")
            # At t = 1 s every channel is at its key 1000 exactly.
            header, row = out.strip().splitlines()[:2]
            values = [float(x) for x in row.split(",")[1:]]
            expected = [round(math.sin(1000 * 0.01 + c) * 50, 3) for c in range(8)]
            if any(abs(a - b) > 1e-9 for a, b in zip(values, expected)) or len(values) != 8:
                failures.append(f"{name}: sampled {values}, the keys say {expected}")
    for f in failures:
        print("FAIL:", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
