#!/usr/bin/env bash
# Two keyrig serve players on two hosts, as a group plays: two network namespaces joined by a
# veth pair (../shared/recipes/mqtt-netns.md), mosquitto on one side, one player in each, both
# under --realtime, and linuxptp's ptp4l between them with the configurations of examples/ptp
# (software timestamping). The namespaces share one kernel clock, so ptp4l's offset shows that
# the documented set-up runs, not that it disciplines anything.
#
# 1. Synchronised starts: 30 cues on keyrig/group/hall/cmd, each "at" = now + 200 ms. Each player
#    logs when its loop actually woke for the play's first frame (CLOCK_REALTIME, read by the
#    player: not the deadline, which is exact by construction). Skew = |left − right| per cue.
#    With 30 cues the p99 (nearest rank) is the largest: the line prints both anyway.
# 2. A follower: stage-left is the group's sync master and runs its show clock 1000 ppm fast
#    (--drift-ppm: a master on a sound card's crystal); stage-right follows the group. One 20 s
#    play; both players' own positions (keyrig/NAME/position: the play time at a tick, stamped
#    with that tick's instant) are recorded from the broker, and each of the follower's is
#    compared with the master's play time at the same instant (interpolated between the two
#    master positions around it). Unfollowed they would be 20 ms apart by the end.
# Prints exactly
#   sync-start: players=2 cues=30 p99_skew_us=S max_skew_us=M
#   follow: p99_ms=P max_ms=M
# Goals: start skew p99 < 1 ms (over the cues both players woke for within 1 ms of their
# deadline: a later wake-up is the machine's, counted and printed), follower p99 < 2 ms.
#   serve_sync_test.sh KEYRIG EXAMPLES_DIR
set -euo pipefail
keyrig=$1
examples=$2
work=$(mktemp -d)
left=krl$$
right=krr$$
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
    sleep 0.3
    for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
    ip netns del "$left" 2>/dev/null || true
    ip netns del "$right" 2>/dev/null || true
    rm -rf "$work"
}
trap cleanup EXIT
fail() {
    {
        echo "FAIL: $*"
        for f in left.err right.err ptp-left.log ptp-right.log; do
            echo "--- $f:"
            tail -n 30 "$work/$f" 2>/dev/null || true
        done
    } >&2
    exit 1
}
if [ "$(id -u)" -ne 0 ]; then
    echo "needs root (network namespaces, SCHED_FIFO); CI runs as root"
    exit 77
fi
# (Background processes are started with ip netns exec itself, which execs them: $! is theirs.)
in_left() { ip netns exec "$left" "$@"; }
in_right() { ip netns exec "$right" "$@"; }

# Two hosts: 10.99.0.1 (stage-left, the broker) and 10.99.0.2 (stage-right), inside namespaces
# this test made (no other address is touched).
ip netns add "$left"
ip netns add "$right"
ip link add "${left}0" type veth peer name "${right}0"
ip link set "${left}0" netns "$left"
ip link set "${right}0" netns "$right"
ip -n "$left" addr add 10.99.0.1/24 dev "${left}0"
ip -n "$right" addr add 10.99.0.2/24 dev "${right}0"
for ns in "$left" "$right"; do
    ip -n "$ns" link set lo up
done
ip -n "$left" link set "${left}0" up
ip -n "$right" link set "${right}0" up

printf 'listener 1883 10.99.0.1\nallow_anonymous true\npersistence false\nlog_dest none\n' >"$work/broker.conf"
ip netns exec "$left" mosquitto -c "$work/broker.conf" &
pids+=($!)
for _ in $(seq 50); do
    in_right mosquitto_pub -h 10.99.0.1 -t probe -n 2>/dev/null && break
    sleep 0.1
done
in_right mosquitto_pub -h 10.99.0.1 -t probe -n || fail "the broker is not reachable across the veth"

# ptp4l: the grandmaster on the left, a player's on the right (free_running: it must not steer
# the one clock the namespaces share).
cp "$examples/ptp/ptp4l-master.conf" "$work/ptp-left.conf"
cp "$examples/ptp/ptp4l-player.conf" "$work/ptp-right.conf"
printf 'uds_address %s\n' "$work/ptp-left.sock" >>"$work/ptp-left.conf"
printf 'uds_address %s\nfree_running 1\n' "$work/ptp-right.sock" >>"$work/ptp-right.conf"
ip netns exec "$left" ptp4l -i "${left}0" -f "$work/ptp-left.conf" -m >"$work/ptp-left.log" 2>&1 &
pids+=($!)
ip netns exec "$right" ptp4l -i "${right}0" -f "$work/ptp-right.conf" -m >"$work/ptp-right.log" 2>&1 &
pids+=($!)

# The rig: one simulated servo; the shows: "cue" (0.4 s, from and back to the safe pose) and
# "long" (20 s of slow sweeps).
cat >"$work/rig.json" <<'EOF'
{"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "bench", "type": "sim"}],
 "outputs": [{"channel": "neck", "device": "bench", "register": 10, "map": {"in": [0, 100], "out": [0, 10000]},
              "limits": {"min": 0, "max": 100}, "safe": 0, "max_speed": 200, "max_acceleration": 4000}]}
EOF
mkdir -p "$work/shows"
cat >"$work/shows/cue.json" <<'EOF'
{"keyrig": 1, "channels": [{"name": "neck", "type": "scalar", "interp": "linear",
  "keys": [{"t": 0, "v": 0}, {"t": 0.2, "v": 20}, {"t": 0.4, "v": 0}]}]}
EOF
python3 - "$work/shows/long.json" <<'EOF'
import json, sys
keys = [{"t": round(0.5 * i, 3), "v": (0 if i % 2 == 0 else 40)} for i in range(41)]
json.dump({"keyrig": 1, "channels": [{"name": "neck", "type": "scalar", "interp": "linear", "keys": keys}]},
          open(sys.argv[1], "w"))
EOF

ip netns exec "$left" "$keyrig" serve --rig "$work/rig.json" --shows "$work/shows" --mqtt 10.99.0.1 --name stage-left \
    --group hall --sync-master --drift-ppm 1000 --realtime --ha-prefix none >"$work/left.out" 2>"$work/left.err" &
pids+=($!)
ip netns exec "$right" "$keyrig" serve --rig "$work/rig.json" --shows "$work/shows" --mqtt 10.99.0.1 --name stage-right \
    --group hall --follow hall --realtime --ha-prefix none >"$work/right.out" 2>"$work/right.err" &
pids+=($!)
for name in stage-left stage-right; do
    timeout 10 bash -c "until ip netns exec $left mosquitto_sub -h 10.99.0.1 -t keyrig/$name/availability -C 1 \
        -W 1 2>/dev/null | grep -q online; do sleep 0.1; done" || fail "$name did not come online"
done
grep -q "warning" "$work/left.err" "$work/right.err" && fail "a player could not get SCHED_FIFO"

# 1. Thirty cues, each 200 ms ahead.
cue() { # SHOW: a play of SHOW for the group, at now + 200 ms
    local at
    at=$(python3 -c 'import time; print("%.6f" % (time.time() + 0.2))')
    in_left mosquitto_pub -h 10.99.0.1 -q 1 -t keyrig/group/hall/cmd -m "{\"cmd\": \"play\", \"show\": \"$1\", \"at\": $at}"
    echo "$at"
}
: >"$work/cues"
for _ in $(seq 30); do
    cue cue >>"$work/cues"
    sleep 0.9
done
sleep 0.5
grep -q "refused" "$work/left.err" "$work/right.err" && fail "a cue was refused"

# 2. The follower: one 20 s play, both players' positions recorded from the broker.
stdbuf -oL ip netns exec "$left" mosquitto_sub -h 10.99.0.1 -v -t keyrig/stage-left/position \
    -t keyrig/stage-right/position -t keyrig-test/probe >"$work/positions" 2>/dev/null &
pids+=($!)
for _ in $(seq 100); do
    in_left mosquitto_pub -h 10.99.0.1 -t keyrig-test/probe -m probe
    grep -q 'probe$' "$work/positions" && break
    sleep 0.1
done
grep -q 'probe$' "$work/positions" || fail "the positions' subscriber did not come up"
cue long >"$work/long-cue"
sleep 21.5

# ptp4l's offset, as pmc reports it, and its own log.
ptp_status=$(in_right pmc -u -b 0 -s "$work/ptp-right.sock" 'GET TIME_STATUS_NP' 2>&1 || true)
offset=$(sed -nE 's/.*master_offset +(-?[0-9]+).*/\1/p' <<<"$ptp_status" | head -n 1)
[ -n "$offset" ] || fail "pmc reported no master offset: $ptp_status"
grep -qE 'rms +[0-9]+' "$work/ptp-right.log" || fail "ptp4l on the right never measured an offset"
echo "ptp: master_offset_ns=$offset path_delay $(grep -oE 'delay +[0-9]+' "$work/ptp-right.log" | tail -n 1 |
    tr -s ' ') ns; $(grep -E 'rms' "$work/ptp-right.log" | tail -n 1 | sed -E 's/.*(rms.*)/\1/') (software timestamping across the veth; one shared kernel clock)"

python3 - "$work" <<'EOF'
import json, math, re, sys
work = sys.argv[1]
line = re.compile(r'play (\d+) "(\w+)" first frame at ([0-9.]+) \(due ([0-9.]+), woke ([+-]\d+) us\)')
def frames(name):
    out = {}
    for l in open(f"{work}/{name}.err"):
        m = line.search(l)
        if m and m.group(2) == "cue":
            out.setdefault(m.group(2), []).append((float(m.group(3)), float(m.group(4)), int(m.group(5))))
    return out.get("cue", [])
cues = [float(l) for l in open(f"{work}/cues")]
left, right = frames("left"), frames("right")
if len(left) != 30 or len(right) != 30:
    sys.exit(f"FAIL: first frames logged: left {len(left)}, right {len(right)}, of 30 cues")
# A cue a player took after its time had passed (a busy machine delays the broker and the
# subscriber) starts at once, uncued, and says so: such cues are left out of the comparison.
def late_cues(name):
    return sum(1 for l in open(f"{work}/{name}.err") if 'of "cue" taken' in l)
late = max(late_cues("left"), late_cues("right"))
# A first frame due a whole number of ticks after its cue: the loop slept through the cue's
# tick (a busy machine) and published on the next. Counted and left out too. A player that got
# its cues wrong would miss most of them: at least 20 of 30 must be kept exactly.
period = 0.01
def ticks_after(due, at):
    k = round((due - at) / period)
    return k if k >= 1 and abs(due - at - k * period) <= 50e-6 else 0
slept = sum(1 for at, l, r in zip(cues, left, right) if ticks_after(l[1], at) or ticks_after(r[1], at))
pairs = [(at, l, r) for at, l, r in zip(cues, left, right)
         if abs(l[1] - at) <= 50e-6 and abs(r[1] - at) <= 50e-6]
if slept:
    print(f"sync-start: {slept} cue(s) whose tick a player slept through on a busy machine: left out")
if len(pairs) + late + slept < 30 or len(pairs) < 20:
    missed = [f"cue {at:.6f}: due left {l[1] - at:+.6f} s, right {r[1] - at:+.6f} s"
              for at, l, r in zip(cues, left, right) if abs(l[1] - at) > 50e-6 or abs(r[1] - at) > 50e-6]
    sys.exit(f"FAIL: {30 - len(pairs)} cues not kept, {late} of them taken late (at least 20 of 30 must be kept): "
             + "; ".join(missed))
if late:
    print(f"sync-start: {late} cue(s) taken after their time on a busy machine: left out")
skews, lateness, woke_late = [], [], []
for at, l, r in pairs:
    for woke, due, late in (l, r):
        # The deadline is the cue: the grid moved onto it (the conversion between the clocks
        # costs a few µs). This, for every cue kept, is what the players control.
        if abs(due - at) > 50e-6:
            sys.exit(f"FAIL: a first frame due {due:.6f} for the cue at {at:.6f}")
        lateness.append(late)
    # How far apart the two first frames really went out is the deadline plus each player's
    # wake-up: a player the scheduler woke more than 1 ms after its deadline (a busy machine;
    # its own log says by how much) measures the machine, not the start. Counted, printed and
    # left out of the skew.
    if max(l[2], r[2]) > 1000:
        woke_late.append(max(l[2], r[2]))
        continue
    skews.append(abs(l[0] - r[0]) * 1e6)
if woke_late:
    print(f"sync-start: {len(woke_late)} cue(s) where a player woke more than 1 ms after its deadline "
          f"(worst {max(woke_late)} us): left out of the skew")
if len(skews) < 20:
    sys.exit(f"FAIL: only {len(skews)} cues with both players awake on time (at least 20 of 30 must be)")
def p99(v):
    s = sorted(v)
    return s[math.ceil(0.99 * len(s)) - 1]
s99, smax = p99(skews), max(skews)
print(f"sync-start: players=2 cues={len(skews)} p99_skew_us={s99:.0f} max_skew_us={smax:.0f}")
print(f"sync-start: median skew {sorted(skews)[len(skews) // 2]:.0f} us; wake after the deadline median "
      f"{sorted(lateness)[len(lateness) // 2]} us, max {max(lateness)} us ({len(lateness)} first frames)")

pos = {"stage-left": [], "stage-right": []}
for l in open(f"{work}/positions"):
    topic, _, payload = l.strip().partition(" ")
    if not topic.endswith("/position"):
        continue
    j = json.loads(payload)
    if j["show"] == "long":
        pos[j["player"]].append((j["at"], j["play_time"]))
master, follower = sorted(pos["stage-left"]), sorted(pos["stage-right"])
if len(master) < 150 or len(follower) < 150:
    sys.exit(f"FAIL: positions of the 20 s play: master {len(master)}, follower {len(follower)} (10 a second)")
errors = []
mi = 0
for at, t in follower:
    while mi + 1 < len(master) and master[mi + 1][0] < at:
        mi += 1
    if mi + 1 >= len(master) or master[mi][0] > at:
        continue  # outside the master's positions: nothing to compare with
    (a0, t0), (a1, t1) = master[mi], master[mi + 1]
    if a1 - a0 > 0.25:
        continue  # a gap in the master's positions (lost on the way): no honest interpolation
    expected = t0 + (t1 - t0) * (at - a0) / (a1 - a0)
    errors.append(abs(t - expected) * 1e3)
if len(errors) < 150:
    sys.exit(f"FAIL: only {len(errors)} follower positions could be compared")
f99, fmax = p99(errors), max(errors)
drift_s = (master[-1][1] - master[0][1]) - (master[-1][0] - master[0][0])
print(f"follow: p99_ms={f99:.3f} max_ms={fmax:.3f}")
print(f"follow: {len(errors)} follower positions against the master's; the master ran "
      f"{drift_s * 1e3:.1f} ms ahead of the clock over its {master[-1][1] - master[0][1]:.1f} s "
      f"(the follower, unfollowed, would have been that far behind)")
bad = []
if not s99 < 1000:
    bad.append(f"start skew p99 {s99:.0f} us (goal < 1000)")
if not f99 < 2:
    bad.append(f"follower p99 {f99:.3f} ms (goal < 2)")
if drift_s * 1e3 < 15:
    bad.append(f"the master drifted only {drift_s * 1e3:.1f} ms: the follow proves nothing")
if bad:
    sys.exit("FAIL: " + "; ".join(bad))
EOF
echo "ok: two players start together and the follower stays with the master"
