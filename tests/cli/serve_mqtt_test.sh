#!/usr/bin/env bash
# keyrig serve as deployed: mosquitto on the loopback address (a free port), keyrig serve on the
# bench rig (simulated devices) with two shows, and mosquitto's own clients as Home Assistant or a
# show controller would be. keyrig serve runs with --realtime (SCHED_FIFO for its tick thread, as
# a deployed player does; CI runs as root), as a deployed player would. Checks availability and its last will, play / stop / e-stop / reset
# on commands, the status topic, answers to bad commands, and a broker restart in the middle of a
# show (the show runs on, no tick held up by it, the player back on the broker after its backoff).
#   serve_mqtt_test.sh KEYRIG EXAMPLES_DIR
set -euo pipefail
keyrig=$1
examples=$2
work=$(mktemp -d)
broker_pid=""
serve_pid=""
errors_pid=""
cleanup() {
    [ -z "$errors_pid" ] || kill "$errors_pid" 2>/dev/null || true
    [ -z "$serve_pid" ] || kill -9 "$serve_pid" 2>/dev/null || true
    [ -z "$broker_pid" ] || kill "$broker_pid" 2>/dev/null || true
    rm -rf "$work"
}
trap cleanup EXIT
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
printf 'listener %s 127.0.0.1\nallow_anonymous true\npersistence false\nlog_dest none\n' "$port" >"$work/broker.conf"
start_broker() {
    mosquitto -c "$work/broker.conf" &
    broker_pid=$!
    for _ in $(seq 50); do
        mosquitto_pub -h 127.0.0.1 -p "$port" -t probe -n 2>/dev/null && return 0
        sleep 0.1
    done
    echo "mosquitto did not start"
    exit 1
}
fail() {
    {
        echo "FAIL: $*"
        echo "--- keyrig serve's stderr:"
        cat "$work/serve.err" || true
    } >&2
    exit 1
}
# The first message on TOPIC that matches PATTERN (grep -E) within SECONDS, printed.
wait_for() {
    local topic=$1 pattern=$2 seconds=${3:-10} out line
    out=$(mktemp -p "$work")
    stdbuf -oL mosquitto_sub -h 127.0.0.1 -p "$port" -t "$topic" >"$out" 2>/dev/null &
    local sub=$!
    local deadline=$((SECONDS + seconds))
    while [ "$SECONDS" -lt "$deadline" ]; do
        if line=$(grep -m 1 -E "$pattern" "$out"); then
            kill "$sub" 2>/dev/null || true
            echo "$line"
            return 0
        fi
        sleep 0.1
    done
    kill "$sub" 2>/dev/null || true
    fail "nothing like '$pattern' on $topic within $seconds s (last: $(tail -c 300 "$out"))"
}
# keyrig/head/error is not retained: a subscriber that comes after the answer misses it. So one
# listens from before the commands (it is subscribed once its probe comes back), and
# wait_error looks at what arrived after the last check (the line in $error_line).
start_error_log() {
    [ -z "${errors_pid:-}" ] || kill "$errors_pid" 2>/dev/null || true
    stdbuf -oL mosquitto_sub -h 127.0.0.1 -p "$port" -t keyrig/head/error -t keyrig-test/probe >"$work/errors.log" 2>/dev/null &
    errors_pid=$!
    errors_seen=0
    for _ in $(seq 100); do
        mosquitto_pub -h 127.0.0.1 -p "$port" -t keyrig-test/probe -m probe
        grep -q '^probe$' "$work/errors.log" && return 0
        sleep 0.1
    done
    fail "the error topic's subscriber did not come up"
}
wait_error() {
    local pattern=$1 line
    local deadline=$((SECONDS + 10))
    while [ "$SECONDS" -lt "$deadline" ]; do
        if line=$(tail -n +$((errors_seen + 1)) "$work/errors.log" | grep -m 1 -E "$pattern"); then
            errors_seen=$(wc -l <"$work/errors.log")
            error_line=$line
            return 0
        fi
        sleep 0.1
    done
    fail "no error like '$pattern' within 10 s (got: $(tail -n +$((errors_seen + 1)) "$work/errors.log"))"
}
cmd() { mosquitto_pub -h 127.0.0.1 -p "$port" -q 1 -t keyrig/head/cmd -m "$1"; }
field() { # the number after "NAME": in a JSON line
    sed -E "s/.*\"$1\":([0-9.]+).*/\\1/" <<<"$2"
}

mkdir -p "$work/shows"
cp "$examples/animatronic-head.json" "$work/shows/greeting.json"
cp "$examples/animatronic-head.json" "$work/shows/farewell.json"
rig=$examples/animatronic-head.bench.rig.json

# Bad input: exit 2 before anything is opened.
set +e
"$keyrig" serve --rig "$rig" --shows "$work/nowhere" --mqtt "127.0.0.1:$port" 2>"$work/err"
code=$?
set -e
[ "$code" -eq 2 ] && grep -q "not a folder of shows" "$work/err" || fail "a missing show folder: exit $code"
set +e
"$keyrig" serve --rig "$rig" --shows "$work/shows" --mqtt "127.0.0.1:$port" --name 'a/b' 2>"$work/err"
code=$?
set -e
[ "$code" -eq 2 ] && grep -q "topic level" "$work/err" || fail "--name a/b: exit $code"
# Soundtracks: checked at start against one card's format; a card that cannot be opened is exit 3.
mkdir -p "$work/sound"
python3 - "$examples/animatronic-head.json" "$work/sound" <<'PY'
import json, sys, wave
show = json.load(open(sys.argv[1]))
for name, rate, channels in (("a", 48000, 2), ("b", 44100, 2)):
    w = wave.open("%s/%s.wav" % (sys.argv[2], name), "wb")
    w.setnchannels(channels); w.setsampwidth(2); w.setframerate(rate)
    w.writeframes(b"\0\0" * channels * rate)
    w.close()
    show["audio"] = {"file": name + ".wav", "offset": 0}
    json.dump(show, open("%s/%s.json" % (sys.argv[2], name), "w"))
show["audio"] = {"file": "gone.wav"}
json.dump(show, open(sys.argv[2] + "/gone.json.off", "w"))
PY
serve_sound() { # exit code of keyrig serve on the shows of $work/sound, stderr in $work/err
    set +e
    "$keyrig" serve --rig "$rig" --shows "$work/sound" --mqtt "127.0.0.1:$port" "$@" 2>"$work/err"
    code=$?
    set -e
}
serve_sound
[ "$code" -eq 2 ] && grep -q 'b.json.*/audio/file.*44100 Hz, 2 channels.*48000 Hz, 2 channels (show a)' "$work/err" ||
    fail "soundtracks of two rates: exit $code, $(cat "$work/err")"
rm "$work/sound/b.json"
mv "$work/sound/gone.json.off" "$work/sound/gone.json"
serve_sound
[ "$code" -eq 2 ] && grep -q 'gone.json.*/audio/file: cannot open the audio' "$work/err" ||
    fail "a missing soundtrack: exit $code, $(cat "$work/err")"
rm "$work/sound/gone.json"
serve_sound --audio-device keyrig-test-no-such-card
[ "$code" -eq 3 ] && grep -q 'no sound card to play the shows' "$work/err" ||
    fail "no sound card: exit $code, $(cat "$work/err")"
echo "ok: bad input is exit 2 (soundtracks too), no sound card exit 3"

start_broker
"$keyrig" serve --rig "$rig" --shows "$work/shows" --mqtt "127.0.0.1:$port" --name head --group hall --realtime \
    >"$work/serve.out" 2>"$work/serve.err" &
serve_pid=$!
wait_for keyrig/head/availability '^online$' >/dev/null
echo "ok: availability online (retained)"
start_error_log

# A play: the status says so; then a bad command, an unknown show and a play while busy.
cmd '{"cmd": "play", "show": "greeting", "loop": 0}'
s=$(wait_for keyrig/head/status '"state":"playing".*"show":"greeting"')
echo "ok: playing greeting"
cmd '{"cmd": "play", "show": "greeting", "lop": 2}'
wait_error '"pointer":"/lop"'
grep -q 'unknown member' <<<"$error_line" || fail "the error names the rule: $error_line"
cmd '{"cmd": "play", "show": "nope"}'
wait_error 'no show \\"nope\\".*farewell, greeting'
cmd '{"cmd": "play", "show": "farewell"}'
wait_error 'busy: greeting is playing'
echo "ok: bad commands answered on keyrig/head/error"

# The broker restarts in the middle of the show: the show runs on, no tick waits for it, and the
# player is back (online, its status republished) after its backoff.
before=$(wait_for keyrig/head/status '"state":"playing"')
t0=$(date +%s.%N)
kill "$broker_pid"
wait "$broker_pid" 2>/dev/null || true
sleep 2
start_broker
after=$(wait_for keyrig/head/status '"state":"playing".*"connects":2' 40)
t1=$(date +%s.%N)
wait_for keyrig/head/availability '^online$' >/dev/null
start_error_log # its connection went with the broker
k0=$(field ticks "$before")
k1=$(field ticks "$after")
missed=$(field missed_ticks "$after")
echo "broker restart: ticks ${k0} -> ${k1} over $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s across it, missed_ticks=${missed}, max_lateness_us=$(field max_lateness_us "$after")"
# A tick loop that waited for the broker would be late by the outage itself (2 s and the
# reconnect), and its lateness is measured against the deadline it missed: the worst lateness
# says whether the broker held a tick up. Missed ticks are printed: 0 on a quiet machine, and
# any there are come from the scheduler (a 13 ms wake-up beside stress-ng), not the broker.
lateness=$(field max_lateness_us "$after")
[ "$lateness" -lt 100000 ] || fail "a tick was held up ${lateness} µs: $after"
# Each status is at most a second old: the loop ran every tick of the outage but those 2 s.
awk -v k0="$k0" -v k1="$k1" -v a="$t0" -v b="$t1" 'BEGIN { exit !(k1 - k0 >= 100 * (b - a - 2)) }' ||
    fail "the tick loop did not run on through the outage"
echo "ok: broker restart survived"

# E-stop: held until a reset; a play meanwhile is refused; after the reset, idle.
cmd '{"cmd": "estop"}'
wait_for keyrig/head/status '"state":"estop".*"estopped":true' >/dev/null
cmd '{"cmd": "play", "show": "farewell"}'
wait_error 'e-stopped'
cmd '{"cmd": "reset"}'
wait_for keyrig/head/status '"state":"idle".*"estopped":false' >/dev/null
echo "ok: e-stop, refused play, reset"

# Home Assistant: the discovery configs (retained, unique ids, one device), the select and the
# play button (its payload_press as the config gives it), and the configs again when Home
# Assistant says it is online.
config=$(wait_for homeassistant/select/keyrig_head/show/config '"unique_id":"keyrig_head_show"')
grep -q '"options":\["farewell","greeting"\]' <<<"$config" || fail "the select lists the shows: $config"
grep -q '"identifiers":\["keyrig_head"\]' <<<"$config" || fail "one device per player: $config"
button=$(wait_for homeassistant/button/keyrig_head/play/config '"payload_press"')
press=$(python3 -c 'import json, sys; print(json.loads(sys.argv[1])["payload_press"])' "$button")
mosquitto_pub -h 127.0.0.1 -p "$port" -q 1 -t keyrig/head/ha/show/set -m farewell
wait_for keyrig/head/ha/show '^farewell$' >/dev/null
mosquitto_pub -h 127.0.0.1 -p "$port" -q 1 -t keyrig/head/cmd -m "$press"
wait_for keyrig/head/status '"state":"playing".*"show":"farewell"' >/dev/null
cmd '{"cmd": "stop"}'
wait_for keyrig/head/status '"state":"idle".*"show":"farewell"' >/dev/null
mosquitto_pub -h 127.0.0.1 -p "$port" -q 1 -r -t homeassistant/sensor/keyrig_head/state/config -n # gone
mosquitto_pub -h 127.0.0.1 -p "$port" -q 1 -t homeassistant/status -m online
wait_for homeassistant/sensor/keyrig_head/state/config '"unique_id":"keyrig_head_state"' >/dev/null
echo "ok: Home Assistant discovery, select and play button, republished on homeassistant/status"

# A group command, then a stop: the play ramps to its safe pose and the player waits idle.
mosquitto_pub -h 127.0.0.1 -p "$port" -q 1 -t keyrig/group/hall/cmd -m '{"cmd": "play", "show": "farewell", "loop": 0}'
wait_for keyrig/head/status '"state":"playing".*"show":"farewell"' >/dev/null
cmd '{"cmd": "stop"}'
wait_for keyrig/head/status '"state":"idle".*"show":"farewell"' >/dev/null
echo "ok: a group's play, a stop"

# Look-at: the bench rig's neck is live. A point that is not one is answered; points during a
# play are taken (the status counts them; board.LookAtServe measures the aim itself).
mosquitto_pub -h 127.0.0.1 -p "$port" -q 1 -t keyrig/head/look_at -m '{"x": 1, "y": 3}'
wait_error '"pointer":"/z"'
cmd '{"cmd": "play", "show": "greeting", "loop": 0}'
wait_for keyrig/head/status '"state":"playing".*"show":"greeting"' >/dev/null
for _ in 1 2 3; do
    mosquitto_pub -h 127.0.0.1 -p "$port" -q 1 -t keyrig/head/look_at -m '{"x": -1.5, "y": 2.6, "z": 1.0}'
    sleep 0.2
done
wait_for keyrig/head/status '"look_at_points":3' >/dev/null
cmd '{"cmd": "stop"}'
wait_for keyrig/head/status '"state":"idle"' >/dev/null
echo "ok: look_at points taken, a bad one answered"

# kill -9: no goodbye, the broker publishes the last will.
kill -9 "$serve_pid"
wait "$serve_pid" 2>/dev/null || true
serve_pid=""
wait_for keyrig/head/availability '^offline$' >/dev/null
echo "ok: last will offline after kill -9"

# Removed from Home Assistant: every config published empty (retained ones gone).
"$keyrig" serve --rig "$rig" --shows "$work/shows" --mqtt "127.0.0.1:$port" --name head --ha-remove 2>"$work/err" ||
    fail "--ha-remove: $(cat "$work/err")"
left=$(timeout 3 mosquitto_sub -h 127.0.0.1 -p "$port" -t 'homeassistant/+/keyrig_head/+/config' -W 2 2>/dev/null | wc -l || true)
[ "$left" = "0" ] || fail "$left configs left after --ha-remove"
echo "ok: --ha-remove"
