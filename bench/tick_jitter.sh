#!/usr/bin/env bash
# How keyrig's tick loop wakes against what the machine can do: cyclictest (rt-tests), the
# reference for wake-up latency on Linux, then keyrig play --realtime at 1 kHz on the bench rig,
# for the same time and priority, one after the other. Prints both distributions (p50, p99, max,
# wake-ups ≥ 1 ms late), the ratios keyrig / cyclictest of the p99 and of the count ≥ 1 ms (goal
# ≤ 1.2), and the tick's own work time with 64 channels at 1 kHz (goal p99 ≤ 50 µs).
#   bench/tick_jitter.sh [SECONDS] [KEYRIG]       (root, for SCHED_FIFO; default 20 s,
#                                                  build/host-release/cli/keyrig)
# A shared machine makes both figures worse together; compare the ratio, not the numbers.
set -euo pipefail
seconds=${1:-20}
keyrig=${2:-build/host-release/cli/keyrig}
priority=80
here=$(cd "$(dirname "$0")/.." && pwd)
command -v cyclictest >/dev/null || { echo "tick_jitter: needs cyclictest (apt-get install rt-tests)"; exit 77; }
[ -x "$keyrig" ] || { echo "tick_jitter: no $keyrig (cmake --build build/host-release --target keyrig)"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# 1. cyclictest: one thread, a 1 ms interval, memory locked, the same priority; a histogram of
#    every wake-up's latency in µs (up to 100 ms, the rest counted as overflows).
cyclictest -m -p "$priority" -i 1000 -l $((seconds * 1000)) -t 1 -q -h 100000 >"$work/cyclictest.txt" 2>&1

# 2. keyrig play on the bench rig (simulated devices: the tick's own work, not a bus's), at 1 kHz.
"$keyrig" play "$here/examples/animatronic-head.json" --rig "$here/examples/animatronic-head.bench.rig.json" \
    --rate 1000 --loop --duration "$seconds" --realtime --priority "$priority" --status json \
    2>"$work/play.err" | tail -n 1 >"$work/keyrig.json"

# 3. The tick's work with 64 channels: a show and a rig made here, 64 Bézier-eased servos on a
#    simulated device, 1 kHz.
python3 - "$work" <<'PY'
import json, sys
out = sys.argv[1]
channels, outputs = [], []
for i in range(64):
    keys = [{"t": t, "v": (37 * i + 11 * t) % 90, "interp": "bezier" if t % 2 else "catmull_rom"} for t in range(0, 11)]
    channels.append({"name": "s%d" % i, "type": "scalar", "keys": keys})
    outputs.append({"channel": "s%d" % i, "device": "bench", "register": i, "map": {"in": [0, 90], "out": [1000, 2000]},
                    "limits": {"min": 0, "max": 90}, "max_speed": 200, "max_acceleration": 2000, "safe": 45})
json.dump({"keyrig": 1, "name": "64 servos", "channels": channels}, open(out + "/64.json", "w"))
json.dump({"keyrig_rig": 1, "rate_hz": 1000, "devices": [{"name": "bench", "type": "sim"}], "outputs": outputs},
          open(out + "/64.rig.json", "w"))
PY
"$keyrig" play "$work/64.json" --rig "$work/64.rig.json" --rate 1000 --loop --duration "$seconds" --realtime \
    --priority "$priority" --status json 2>"$work/play64.err" | tail -n 1 >"$work/keyrig64.json"

python3 - "$work" "$seconds" <<'PY'
import json, sys
work, seconds = sys.argv[1], sys.argv[2]
hist, overflows = {}, 0
for line in open(work + "/cyclictest.txt"):
    if line.startswith("# Histogram Overflows:"):
        overflows = int(line.split(":")[1])
    elif line[:1].isdigit():
        us, n = line.split()
        hist[int(us)] = int(n)
total = sum(hist.values()) + overflows
def percentile(p):
    rank, seen = -(-p * total // 100), 0
    for us in sorted(hist):
        seen += hist[us]
        if seen >= rank:
            return us
    return max(hist)
ct_max = max([us for us, n in hist.items() if n] or [0])
ct_1ms = sum(n for us, n in hist.items() if us >= 1000) + overflows
k = json.load(open(work + "/keyrig.json"))
k64 = json.load(open(work + "/keyrig64.json"))
kl, kw = k["lateness"], k64["work"]
wakeups = k["ticks"]
print("tick-jitter: %s s at 1 kHz, SCHED_FIFO %s" % (seconds, 80))
print("tick-jitter: cyclictest wake-ups=%d p50_us=%d p99_us=%d max_us=%s at_least_1ms=%d" %
      (total, percentile(50), percentile(99), ("%d" % ct_max) + ("+ (%d overflows)" % overflows if overflows else ""), ct_1ms))
print("tick-jitter: keyrig     wake-ups=%d p50_us=%d p99_us=%d max_us=%d at_least_1ms=%d missed_ticks=%d" %
      (wakeups, kl["p50_us"], kl["p99_us"], kl["max_us"], kl["at_least_1ms"], k["missed_ticks"]))
p99_ratio = kl["p99_us"] / max(percentile(99), 1)
# Wake-ups ≥ 1 ms late per wake-up, keyrig's over cyclictest's (none on either: 1).
r1 = (kl["at_least_1ms"] / max(wakeups, 1)) / (ct_1ms / max(total, 1)) if ct_1ms else (1.0 if kl["at_least_1ms"] == 0 else float("inf"))
print("tick-jitter: ratio keyrig/cyclictest p99=%.2f at_least_1ms=%.2f (goal <= 1.2: %s)" %
      (p99_ratio, r1, "met" if p99_ratio <= 1.2 and r1 <= 1.2 else "NOT met"))
print("tick-work: 64 channels at 1 kHz: p50_us=%d p99_us=%d max_us=%d ticks=%d (goal p99 <= 50: %s)" %
      (kw["p50_us"], kw["p99_us"], kw["max_us"], k64["ticks"], "met" if kw["p99_us"] <= 50 else "NOT met"))
PY
