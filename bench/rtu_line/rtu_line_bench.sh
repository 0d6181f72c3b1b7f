#!/usr/bin/env bash
# Modbus RTU at line rate: keyrig play at a 1 kHz tick drives one 8-register FC16 device at
# 115200 baud 8N1 through paced_pty_relay (a serial line that takes each character's 10 bit
# times) to the independent pymodbus RTU slave, for SECONDS. Prints `rtu-line:` lines: writes per
# second against the byte-time bound of one exchange (request 25 bytes + reply 8 bytes = 33
# characters = 2.86 ms: 349.7 writes/s), the share of the bound (goal ≥ 80 %), keyrig's own
# turnaround (reply received → next request sent) apart from pymodbus's (request received →
# reply sent), the errors keyrig counted, and the line's pacing (no two bytes closer than a
# character time).
#   bench/rtu_line/rtu_line_bench.sh [SECONDS] [KEYRIG] [RELAY] [FRAME_GAP_US]
# Defaults: 10 s, build/host-release/cli/keyrig, build/host-release/bench/paced_pty_relay, 0 (the
# rig's frame_gap_us: 1750 keeps the spec's inter-frame silence, at a cost in writes per second).
# With RTU_LINE_CHECK=1 it also fails (exit 1) unless every request got its reply, every write
# reached the slave whole, keyrig counted no error, the line kept its pacing and keyrig kept the
# frame gap: properties, not speeds — the speeds are printed, for docs/performance.md.
set -euo pipefail
seconds=${1:-10}
here=$(cd "$(dirname "$0")/../.." && pwd)
keyrig=${2:-$here/build/host-release/cli/keyrig}
relay=${3:-$here/build/host-release/bench/paced_pty_relay}
frame_gap=${4:-0}
for f in "$keyrig" "$relay"; do
    [ -x "$f" ] || { echo "rtu_line_bench: no $f (cmake --build build/host-release --target keyrig paced_pty_relay)"; exit 77; }
done
/usr/bin/python3 -c "import pymodbus.server, serial_asyncio" 2>/dev/null ||
    { echo "rtu_line_bench: needs python3-pymodbus and python3-serial-asyncio"; exit 77; }
work=$(mktemp -d)
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
    wait 2>/dev/null || true
    rm -rf "$work"
}
trap cleanup EXIT

/usr/bin/python3 - "$work" "$seconds" "$frame_gap" <<'PY'
import json, sys
work, seconds, frame_gap = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
channels, outputs = [], []
for i in range(8):
    # Every register changes every tick: each write carries all 8.
    channels.append({"name": f"s{i}", "type": "scalar", "interp": "linear",
                     "keys": [{"t": 0, "v": 0}, {"t": seconds, "v": 90}]})
    outputs.append({"channel": f"s{i}", "device": "line", "register": i, "format": "u16",
                    "map": {"in": [0, 90], "out": [1000 + i, 2000 + i]}})
json.dump({"keyrig": 1, "name": "RTU line rate", "channels": channels}, open(work + "/show.json", "w"))
json.dump({"keyrig_rig": 1, "name": "one FC16 device at 115200", "rate_hz": 1000,
           "devices": [{"name": "line", "type": "modbus-rtu", "port": work + "/keyrig-side", "baud": 115200,
                        "frame_gap_us": frame_gap, "unit": 1,
                        # a reply late on a loaded machine is not an error here: only a missing one
                        "timeout_ms": 500, "fault_after_ms": 5000}],
           "outputs": outputs}, open(work + "/rig.json", "w"))
PY

"$relay" --baud 115200 --link-a "$work/keyrig-side" --link-b "$work/slave-side" --ready "$work/ready" \
    >"$work/relay.json" 2>"$work/relay.err" &
relay_pid=$!
pids+=("$relay_pid")
for _ in $(seq 100); do [ -e "$work/ready" ] && break; sleep 0.05; done
/usr/bin/python3 "$here/tests/support/modbus_slave.py" --rtu "$work/slave-side" --unit 1 --log "$work/slave.log" \
    2>"$work/slave.err" &
pids+=("$!")
sleep 1.5 # pymodbus opening its port

"$keyrig" play "$work/show.json" --rig "$work/rig.json" --realtime --status json >"$work/play.json" 2>"$work/play.err" || {
    echo "rtu_line_bench: keyrig play failed:"; cat "$work/play.err"; exit 1; }
kill -TERM "$relay_pid"
wait "$relay_pid" || true

/usr/bin/python3 - "$work" "$frame_gap" "${RTU_LINE_CHECK:-0}" <<'PY'
import json, sys
work, frame_gap, check = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"
relay = json.loads(open(work + "/relay.json").read())
summary = [json.loads(l) for l in open(work + "/play.json") if l.strip()][-1]
line = summary["devices"]["line"]
errors, written, lost = line["errors"], line["written"], line["losses"]
logged = [json.loads(l) for l in open(work + "/slave.log") if l.strip()]
full = sum(1 for w in logged if w["fc"] == 16 and len(w["values"]) == 8)
share = relay["writes_per_s"] / relay["bound_writes_per_s"] if relay["bound_writes_per_s"] else 0
s, m = relay["slave_turnaround"], relay["master_turnaround"]
print(f"rtu-line: frame_gap_us {frame_gap}: {relay['writes_per_s']:.1f} writes/s at {relay['baud']} baud, bound {relay['bound_writes_per_s']:.1f}/s "
      f"({relay['request_bytes_max']} + {relay['reply_bytes_max']} characters = {relay['exchange_bound_us']:.0f} µs): "
      f"{100 * share:.1f} % of the byte-time bound" +
      (f" (goal >= 80 %: {'met' if share >= 0.8 else 'NOT met'})" if frame_gap == 0 else
       f"; {100 * relay['writes_per_s'] * (relay['exchange_bound_us'] + frame_gap) / 1e6:.1f} % of the bound with the "
       f"frame gap ({relay['exchange_bound_us']:.0f} + {frame_gap} µs)"))
print(f"rtu-line: frame_gap_us {frame_gap}: keyrig turnaround min {m['min_us']:.0f} µs p50 {m['p50_us']:.0f} µs p99 {m['p99_us']:.0f} µs max {m['max_us']:.0f} µs; "
      f"pymodbus turnaround p50 {s['p50_us']:.0f} µs p99 {s['p99_us']:.0f} µs max {s['max_us']:.0f} µs")
print(f"rtu-line: frame_gap_us {frame_gap}: {relay['requests']} requests, {relay['replies']} replies, {full} logged by the slave as FC16 of 8 "
      f"registers; keyrig wrote {written}, errors {errors}, losses {lost}; line pacing: closest bytes {relay['min_byte_gap_us']:.1f} µs apart "
      f"(a character is {relay['char_us']:.1f} µs)")
problems = []
if relay["requests"] < 100 or abs(relay["requests"] - relay["replies"]) > 1:
    problems.append(f"{relay['requests']} requests but {relay['replies']} replies")
if relay["request_bytes_max"] != 25 or relay["reply_bytes_max"] != 8:
    problems.append("requests are not 25 bytes and replies 8 (FC16 of 8 registers)")
if full < relay["requests"] - 1 or errors or lost:
    problems.append(f"{full} whole writes logged of {relay['requests']}, {errors} errors, {lost} losses")
if relay["min_byte_gap_us"] < relay["char_us"] - 0.01:
    problems.append(f"bytes {relay['min_byte_gap_us']} µs apart, under a character time")
if m["n"] and m["min_us"] < frame_gap:
    problems.append(f"keyrig sent a request {m['min_us']} µs after a reply, under its frame gap {frame_gap} µs")
for p in problems:
    print("FAIL: rtu-line:", p)
if check and problems:
    sys.exit(1)
json.dump({"relay": relay, "share": share, "errors": errors, "written": written, "losses": lost,
           "logged_full_writes": full}, open(work + "/result.json", "w"))
PY
cp "$work/result.json" "${RTU_LINE_RESULT:-/dev/null}" 2>/dev/null || true
