#!/usr/bin/python3
"""`"interp": "monotone"` against an independent implementation: SciPy's PchipInterpolator.

Random scalar and vec3 channels (uneven key spacing, from 10 ms to 2 s, flat runs, turns) are
sampled by `keyrig sample` in double (within 1e-9 of the range), float (2e-5) and Q16.16 fixed point
(within 2e-4 of the range, plus a few Q16.16 steps); and the property the mode exists for is
checked on keyrig's own samples: between two keys the curve stays within their values.

  monotone_vs_scipy.py KEYRIG
"""
import json
import random
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

keyrig = sys.argv[1]
rng = random.Random(16)
failures = 0
checked = 0


def fail(message):
    global failures
    failures += 1
    if failures <= 20:
        print("FAIL:", message)


with tempfile.TemporaryDirectory() as work:
    for case in range(60):
        n = rng.randint(2, 12)
        times, t = [], 0.0
        for _ in range(n):
            times.append(round(t, 6))
            t += rng.choice([0.01, 0.05, 0.3, 1.0, 2.0]) * rng.uniform(0.5, 1.5)
        vec = case % 3 == 2
        dims = 3 if vec else 1
        values = []
        for k in range(n):
            if k > 0 and rng.random() < 0.2:
                values.append(list(values[-1]))  # a flat run
            else:
                values.append([round(rng.uniform(-500, 500), 4) for _ in range(dims)])
        keys = [{"t": times[k], "v": values[k] if vec else values[k][0]} for k in range(n)]
        show = {"keyrig": 1, "channels": [{"name": "c", "type": "vec3" if vec else "scalar", "interp": "monotone",
                                           "keys": keys}]}
        path = Path(work) / f"m{case}.json"
        path.write_text(json.dumps(show))
        at = sorted({round(rng.uniform(times[0], times[-1]), 6) for _ in range(200)} | set(times))
        span = max(max(v) for v in values) - min(min(v) for v in values) or 1.0
        reference = PchipInterpolator(np.array(times), np.array(values), axis=0)(np.array(at))
        for numeric, tolerance in (("double", 1e-9 * span + 1e-12), ("float", 2e-5 * span),
                                   ("fixed", 2e-4 * span + 8 / 65536)):
            out = subprocess.run([keyrig, "sample", str(path), "--numeric", numeric,
                                  "--at", ",".join(f"{x:.6f}" for x in at)],
                                 capture_output=True, text=True)
            if out.returncode != 0:
                fail(f"case {case} {numeric}: keyrig sample exited {out.returncode}: {out.stderr}")
                continue
            rows = [list(map(float, line.split(","))) for line in out.stdout.splitlines()[1:]]
            for row, want in zip(rows, reference):
                got = row[1:]
                want = np.atleast_1d(want)
                checked += 1
                if max(abs(g - w) for g, w in zip(got, want)) > tolerance:
                    fail(f"case {case} {numeric} at t={row[0]}: keyrig {got}, SciPy {list(want)} (keys {keys})")
            if numeric == "double":
                # Never beyond the two keys around each sample.
                for row in rows:
                    k = max(i for i in range(n) if times[i] <= row[0] + 1e-9)
                    k = min(k, n - 2)
                    for d in range(dims):
                        lo, hi = sorted((values[k][d], values[k + 1][d]))
                        if not lo - 1e-9 * span <= row[1 + d] <= hi + 1e-9 * span:
                            fail(f"case {case} at t={row[0]}: {row[1 + d]} outside the keys' {lo} … {hi}")

print(f"{checked} samples compared with SciPy's PchipInterpolator (double and Q16.16); {failures} failure(s)")
sys.exit(1 if failures else 0)
