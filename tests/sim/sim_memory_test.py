#!/usr/bin/python3
"""keyrig sim runs in memory that does not grow with the run, and loses no time.

  sim_memory_test.py KEYRIG SHOW RIG SHORT_LOOPS LONG_LOOPS [MAX_RSS_MB]

Runs `keyrig sim SHOW --rig RIG --loop N` for both loop counts (the trace decimated, as a long
run writes it by default) and checks:
  - peak RSS (the kernel's count for the child, not a sample of it): the long run's is within
    10 MB of the short run's, and with MAX_RSS_MB within that too;
  - no drift: every further play of the show costs exactly its length in ticks (show time at tick
    k is computed from k), so the tick counts differ by (LONG − SHORT) × show ticks exactly;
  - the decimated trace.csv stays within its bound (about 20,000 rows per output).
"""
import json
import os
import re
import resource
import subprocess
import sys
import tempfile


def run(keyrig, show, rig, loops, out):
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    p = subprocess.run([keyrig, "sim", show, "--rig", rig, "--loop", str(loops), "--trace", "decimated", "--out", out],
                       capture_output=True, text=True)
    rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    if p.returncode != 0:
        sys.exit(f"keyrig sim --loop {loops} exited {p.returncode}: {p.stderr}")
    # ru_maxrss of children is the largest child so far: run the short one first.
    m = re.search(r"keyrig sim: (\d+) ticks \(([\d.]+) s of virtual time\), (\w+) \(([^)]*)\)", p.stdout)
    if not m:
        sys.exit(f"no summary line in: {p.stdout}")
    return {"ticks": int(m.group(1)), "seconds": float(m.group(2)), "state": m.group(3), "reason": m.group(4),
            "rss_mb": rss_mb, "rows": sum(1 for _ in open(os.path.join(out, "trace.csv"))) - 1}


def main():
    keyrig, show, rig, short_loops, long_loops = sys.argv[1:6]
    max_rss = float(sys.argv[6]) if len(sys.argv) > 6 else 0
    short_loops, long_loops = int(short_loops), int(long_loops)
    with open(show) as f:
        doc = json.load(f)
    with open(rig) as f:
        rate = json.load(f).get("rate_hz", 100)
    show_end = max(k["t"] for c in doc["channels"] for k in c["keys"])
    show_ticks = round(show_end * rate)
    with tempfile.TemporaryDirectory() as tmp:
        a = run(keyrig, show, rig, short_loops, os.path.join(tmp, "short"))
        b = run(keyrig, show, rig, long_loops, os.path.join(tmp, "long"))
    outputs = 11  # rows per tick in the example rig's trace (its axes and lines)
    print(f"sim-memory: --loop {short_loops}: {a['ticks']} ticks, {a['seconds']:.0f} s, peak RSS {a['rss_mb']:.1f} MB; "
          f"--loop {long_loops}: {b['ticks']} ticks, {b['seconds']:.0f} s, peak RSS {b['rss_mb']:.1f} MB, "
          f"trace {b['rows']} rows")
    failures = []
    if not (a["state"] == b["state"] == "done" and a["reason"] == b["reason"] == "show end"):
        failures.append(f"both runs end at the show's end: {a['state']} ({a['reason']}), {b['state']} ({b['reason']})")
    if b["ticks"] - a["ticks"] != (long_loops - short_loops) * show_ticks:
        failures.append(f"drift: {b['ticks'] - a['ticks']} ticks for {long_loops - short_loops} more plays of "
                        f"{show_ticks} ticks each")
    if b["rss_mb"] > a["rss_mb"] + 10:
        failures.append(f"memory grows with the run: {a['rss_mb']:.1f} MB → {b['rss_mb']:.1f} MB")
    if max_rss and b["rss_mb"] > max_rss:
        failures.append(f"peak RSS {b['rss_mb']:.1f} MB > {max_rss} MB")
    if b["rows"] > 1.2 * 20000 * outputs:
        failures.append(f"the decimated trace has {b['rows']} rows")
    for f in failures:
        print("FAIL", f)
    sys.exit(1 if failures else 0)


main()
