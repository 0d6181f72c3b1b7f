#!/usr/bin/env bash
# keyrig's command line as a user meets it: exit codes, what goes to stdout and stderr, the CSV.
# Usage: cli_test.sh KEYRIG EXAMPLES_DIR [MODBUS GPIOD AUDIO]   (ON/OFF: how keyrig was built; default ON)
set -u
keyrig=$1
examples=$2
modbus=${3:-ON}
gpiod=${4:-ON}
audio=${5:-ON}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
passed=0
failed=0

# run NAME EXPECTED_EXIT CMD...: runs CMD, keeps stdout/stderr in $work/out, $work/err
run() {
    local name=$1 expected=$2
    shift 2
    "$@" >"$work/out" 2>"$work/err"
    local rc=$?
    if [ "$rc" -eq "$expected" ]; then
        ok=1
    else
        ok=0
        echo "FAIL $name: exit $rc, expected $expected"
        sed 's/^/  stderr: /' "$work/err" | head -5
    fi
    current=$name
}
check() { # check DESCRIPTION CONDITION...
    local what=$1
    shift
    if [ "$ok" -eq 1 ] && "$@"; then
        passed=$((passed + 1))
    else
        failed=$((failed + 1))
        echo "FAIL $current: $what"
    fi
}
empty_stdout() { [ ! -s "$work/out" ]; }
stdout_has() { grep -qF -- "$1" "$work/out"; }
stderr_has() { grep -qE -- "$1" "$work/err"; }
line() { sed -n "$1p" "$work/out"; }

demo=$examples/demo.json
printf '{"keyrig": 1, "channels": [{"name": "c", "type": "scalar",\n "keys": [{"t": 0, "v": 1}, {"t": 0, "v": 2}]}]}\n' >"$work/bad.json"

run help 0 "$keyrig" --help
check "--help lists the subcommands" stdout_has "sample"
run check-help 0 "$keyrig" check --help
check "check --help shows SHOW" stdout_has "SHOW"
run sample-help 0 "$keyrig" sample --help
check "sample --help shows --numeric" stdout_has "--numeric"
run no-subcommand 2 "$keyrig"
check "usage error goes to stderr" stderr_has "keyrig"

run check-valid 0 "$keyrig" check "$demo"
check "valid show summary" stdout_has "ok: 3 channels, 9 keys"
run check-invalid 2 "$keyrig" check "$work/bad.json"
check "positioned problem FILE:LINE:COL: POINTER: message" stderr_has "bad.json:2:35: /channels/0/keys/1/t: key times must increase strictly"
check "nothing on stdout" empty_stdout
run check-missing 2 "$keyrig" check "$work/none.json"
check "missing file named" stderr_has "none.json: cannot read the show: no such file"
run check-directory 2 "$keyrig" check "$work"
check "directory refused" stderr_has "is a directory"

head_show=$examples/animatronic-head.json
run check-rig 0 "$keyrig" check "$head_show" --rig "$examples/animatronic-head.rig.json"
check "rig summary" stdout_has "ok: 7 outputs"
printf '{"keyrig_rig": 1, "rate_hz": 100,\n "devices": [{"name": "bus", "type": "modbus-tcp", "host": "h"}],\n "outputs": [{"channel": "neck", "device": "bus", "register": 3}]}\n' >"$work/rig.json"
run check-rig-mismatch 2 "$keyrig" check "$head_show" --rig "$work/rig.json"
check "type mismatch with its place" stderr_has 'rig.json:3:26: /outputs/0/channel: this output needs a scalar channel; "neck" is quat'
check "nothing on stdout" empty_stdout
run sample-at 0 "$keyrig" sample "$demo" --at 0,0.5,1.0,2.75
check "header in channel order" [ "$(line 1)" = "t,jaw,head.w,head.x,head.y,head.z,eye_rgb.x,eye_rgb.y,eye_rgb.z" ]
check "times exactly as asked" [ "$(cut -d, -f1 "$work/out" | tr '\n' ' ')" = "t 0 0.5 1.0 2.75 " ]
check "key value at a key time" [ "$(line 4 | cut -d, -f2)" = "30" ]
# jaw at 0.5 s: the Bézier (0,0) (0.2,0) (0.7,35) (1,30) solved independently by bisection
# gives 18.482614050515572.
check "Bézier value at 0.5 s" awk -F, 'NR==3 { d = $2 - 18.482614050515572; exit !(d < 1e-12 && d > -1e-12) }' "$work/out"
check "at least 9 significant digits" [ "$(line 3 | cut -d, -f2 | tr -d '.-' | sed 's/^0*//' | wc -c)" -gt 9 ]
run sample-range 0 "$keyrig" sample "$demo" --from 0 --to 1 --step 0.25 --channels eye_rgb
check "range times" [ "$(cut -d, -f1 "$work/out" | tr '\n' ' ')" = "t 0 0.25 0.5 0.75 1 " ]
check "selected channel only" [ "$(line 1)" = "t,eye_rgb.x,eye_rgb.y,eye_rgb.z" ]
run sample-fixed 0 "$keyrig" sample "$demo" --at 1 --numeric fixed --channels jaw
check "fixed point exact at a key" [ "$(line 2)" = "1,30" ]
run sample-float 0 "$keyrig" sample "$demo" --at 0.5 --numeric float --channels jaw
check "float within 1e-6 of the range (30)" awk -F, 'NR==2 { d = $2 - 18.482614050515572; exit !(d < 3e-5 && d > -3e-5) }' "$work/out"

run sample-invalid-show 2 "$keyrig" sample "$work/bad.json" --at 0
check "no partial CSV" empty_stdout
check "problem reported" stderr_has "bad.json:2:35"
run sample-no-times 2 "$keyrig" sample "$demo"
check "missing times explained" stderr_has "either --at"
run sample-bad-time 2 "$keyrig" sample "$demo" --at 0,soon
check "bad time named" stderr_has '"soon" is not a time'
run sample-bad-channel 2 "$keyrig" sample "$demo" --at 0 --channels nose
check "unknown channel named" stderr_has 'no channel "nose"'
check "no CSV" empty_stdout
run sample-bad-numeric 2 "$keyrig" sample "$demo" --at 0 --numeric half
check "bad numeric named" stderr_has "numeric"
run sample-zero-step 2 "$keyrig" sample "$demo" --from 0 --to 1 --step 0
check "zero step refused" stderr_has "step"

run compile 0 "$keyrig" compile "$demo" -o "$work/clip.hpp" --namespace demo_clip
check "header written" grep -q "namespace demo_clip" "$work/clip.hpp"
check "nothing on stdout" empty_stdout
run compile-bad-namespace 2 "$keyrig" compile "$demo" -o "$work/clip2.hpp" --namespace 9lives
check "namespace rule named" stderr_has "must be a C\+\+ identifier"
run compile-invalid-show 2 "$keyrig" compile "$work/bad.json" -o "$work/clip3.hpp"
check "no header for an invalid show" [ ! -e "$work/clip3.hpp" ]

# compile --rig: the rig's player tables beside the clip; the header builds a player on the host.
headshow=$examples/animatronic-head.json
headrig=$examples/animatronic-head.rig.json
run compile-rig 0 "$keyrig" compile "$headshow" --rig "$headrig" -o "$work/tables.hpp" --namespace head
check "the rig's axes are in the header" grep -q 'inline constexpr unsigned axis_count = 7;' "$work/tables.hpp"
check "the eyes' gamma table is in the header" grep -q 'inline constexpr std::int32_t gamma_0\[\]' "$work/tables.hpp"
check "nothing on stdout" empty_stdout
cat >"$work/tables.cpp" <<'CPP'
// The compiled tables as the player reads them: the jaw's envelope and map, the eyes' unit range.
#include <cstdio>
#include "tables.hpp"
int main() {
    constexpr auto rig = head::rig();
    const auto& jaw = rig.axes[0];
    std::printf("%s %d %d %d %d %d %d %d\n", head::axis_names[0], jaw.address, jaw.limits.max.raw() >> 16,
                jaw.limits.max_speed.raw() >> 16, jaw.limits.max_acceleration.raw() >> 16,
                static_cast<int>(jaw.map.out1 >> 16), rig.axes[2].limits.max.raw(), rig.rate_hz);
}
CPP
# The player's headers under the prefix a firmware build gives them (as kr_public_headers does).
mkdir -p "$work/include/kr/firmware" && ln -s "$(cd "$examples/../firmware/player" && pwd)" "$work/include/kr/firmware/player"
if c++ -std=c++20 -I"$examples/../core/include" -I"$examples/../hal/include" -I"$work/include" -I"$work" \
    "$work/tables.cpp" -o "$work/tables" 2>"$work/cc-err" && "$work/tables" >"$work/tables-out"; then
    # The rig file's jaw: register 10, limits 0…40, 120 °/s, 2000 °/s², map out 2000; RGB max 1.0.
    check "the header's tables hold the rig file's values" grep -qx 'jaw 10 40 120 2000 2000 65536 100' "$work/tables-out"
else
    ok=1
    check "the header with the rig compiles ($(head -c 300 "$work/cc-err"))" false
fi
sed 's/"max_acceleration": 2000/"max_acceleration": 50000/' "$headrig" >"$work/fast.rig.json"
run compile-rig-out-of-range 2 "$keyrig" compile "$headshow" --rig "$work/fast.rig.json" -o "$work/fast.hpp"
check "a value Q16.16 cannot hold is a positioned error" stderr_has 'fast.rig.json:[0-9]+:[0-9]+: /outputs/0/max_acceleration: 50000 is beyond what the fixed-point player holds'
check "no header is written" [ ! -e "$work/fast.hpp" ]
run sim-fixed-out-of-range 2 "$keyrig" sim "$headshow" --rig "$work/fast.rig.json" --numeric fixed --out "$work/simfast"
check "sim --numeric fixed refuses it too" stderr_has '/outputs/0/max_acceleration: 50000 is beyond'
run sim-double-wide 0 "$keyrig" sim "$headshow" --rig "$work/fast.rig.json" --out "$work/simwide"
check "in double the same rig simulates" [ -s "$work/simwide/trace.csv" ]
run sim-bad-numeric 2 "$keyrig" sim "$headshow" --numeric q8 --out "$work/simq8"
check "--numeric names its choices" stderr_has "double|fixed|numeric"

# Catmull-Rom on uneven keys swings far past them: check says so (exit 0) and names monotone.
printf '{"keyrig": 1, "channels": [{"name": "a", "type": "scalar", "interp": "catmull_rom",\n "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 10}, {"t": 1.01, "v": 0}]}]}\n' >"$work/swing.json"
run check-swing 0 "$keyrig" check "$work/swing.json"
check "the swing is a positioned warning" stderr_has 'swing.json:2:[0-9]+: /channels/0/keys/0: warning: Catmull-Rom goes 14[0-9.]+ past its keys'
check "it suggests monotone" stderr_has '"monotone" or "bezier"'
check "the show is still ok" stdout_has "ok: 1 channels"
sed 's/catmull_rom/monotone/' "$work/swing.json" >"$work/calm.json"
run check-monotone 0 "$keyrig" check "$work/calm.json"
check "monotone: no warning" sh -c "! grep -q warning '$work/err'"
run sample-monotone 0 "$keyrig" sample "$work/calm.json" --at 0.7
check "monotone stays within its keys (0 … 10)" sh -c "awk -F, 'NR==2 { exit !(\$2 >= 0 && \$2 <= 10) }' '$work/out'"

# keyrig play on the simulated bench rig (every device simulated: runs anywhere).
head=$examples/animatronic-head.json
bench=$examples/animatronic-head.bench.rig.json
run play-sim 0 "$keyrig" play "$head" --rig "$bench" --from 5 --status json
check "status lines are JSON with a summary last" sh -c "tail -n 1 '$work/out' | grep -q '\"type\":\"summary\"'"
check "the summary says the show ended" stdout_has '"reason":"show end"'
check "the summary has the exit code" stdout_has '"exit_code":0'
check "per-device counters" stdout_has '"neck_board":{"written":'
run play-speed 0 "$keyrig" play "$head" --rig "$bench" --from 5.5 --speed 2 --loop=2
check "a text summary on stderr without --status" stderr_has "keyrig play: done \(show end\)"
check "nothing on stdout without --status" empty_stdout
run play-duration 0 "$keyrig" play "$head" --rig "$bench" --duration 0.3 --status json
check "--duration stops with the stop ramp" stdout_has '"reason":"stop requested"'
run play-bad-from 2 "$keyrig" play "$head" --rig "$bench" --from 99
check "--from outside the show named" stderr_has "--from 99 is outside the show"
run play-bad-loop 2 "$keyrig" play "$head" --rig "$bench" --loop=0
check "--loop=0 refused" stderr_has "--loop takes a count"
run play-no-rig 2 "$keyrig" play "$head"
check "--rig is required" stderr_has "rig"
run play-bad-show 2 "$keyrig" play "$work/bad.json" --rig "$bench"
check "an invalid show is refused before any device" stderr_has "nothing was played"
printf '{"keyrig_rig": 1, "devices": [{"name": "b", "type": "sim"}], "outputs": [{"channel": "nose", "device": "b", "register": 1}]}' >"$work/wrong.rig.json"
run play-rig-mismatch 2 "$keyrig" play "$head" --rig "$work/wrong.rig.json"
check "a rig channel the show lacks is named with its place" stderr_has 'wrong.rig.json:1:[0-9]+: /outputs/0/channel: the show has no channel "nose"'
printf '{"keyrig_rig": 1, "devices": [{"name": "b", "type": "modbus-tcp", "host": "127.0.0.1", "port": 1, "fault_after_ms": 200}], "outputs": [{"channel": "jaw", "device": "b", "register": 1}]}' >"$work/closed.rig.json"
run play-no-device 3 "$keyrig" play "$head" --rig "$work/closed.rig.json"
if [ "$modbus" = ON ]; then
    check "an unreachable Modbus device is exit 3, named" stderr_has '/devices/0 \("b"\): no Modbus connection to 127.0.0.1:1'
else
    check "a Modbus device without Modbus support is exit 3, named" stderr_has '/devices/0 \("b"\): this keyrig was built without Modbus support'
fi
printf '{"keyrig_rig": 1, "devices": [{"name": "p", "type": "gpiod", "chip": "gpiochip-none"}], "outputs": [{"channel": "smile", "device": "p", "line": 3}]}' >"$work/nochip.rig.json"
run play-no-chip 3 "$keyrig" play "$head" --rig "$work/nochip.rig.json"
if [ "$gpiod" = ON ]; then
    check "a missing GPIO chip is exit 3, named" stderr_has 'gpiochip-none'
else
    check "a GPIO device without GPIO support is exit 3, named" stderr_has '/devices/0 \("p"\): this keyrig was built without GPIO support'
fi

run sim 0 "$keyrig" sim "$head" --rig "$examples/animatronic-head.rig.json" --out "$work/sim"
check "sim writes the report" [ -s "$work/sim/report.html" ]
check "sim writes the trace" sh -c "head -n 1 '$work/sim/trace.csv' | grep -q '^tick,time_s,show_time_s,state,output,sampled,envelope,device,actuator$'"
check "sim writes a plot per output" [ -s "$work/sim/plots/neck.pan.svg" ]
check "sim says where the report is" stdout_has "report: $work/sim/report.html"
check "no progress bar when stderr is not a terminal" sh -c "! grep -q 'keyrig sim \[' '$work/err'"
run sim-no-rig 0 "$keyrig" sim "$demo" --out "$work/sim2"
check "sim without a rig plots every channel" [ -s "$work/sim2/plots/jaw.svg" ]
printf '{"keyrig": 1, "channels": [{"name": "c", "type": "scalar", "keys": [{"t": 0, "v": 0}, {"t": 1.5, "v": 1}]}]}' >"$work/short.json"
if command -v script >/dev/null; then
    # A terminal (script's pty) and a run over a second (--realtime): the progress bar appears.
    run sim-progress 0 script -qec "'$keyrig' sim '$work/short.json' --realtime --out '$work/sim4'" /dev/null
    check "a progress bar on a terminal for a run over a second" stdout_has "keyrig sim [####"
    check "the bar reaches 100 %" stdout_has "100%"
fi
# Channel names that would end a C++ string literal early (a final backslash escapes the closing
# quote: the next name's text becomes code) reach the header escaped.
cat >"$work/names.json" <<'JSON'
{"keyrig": 1, "channels": [
  {"name": "ends in a backslash \\", "type": "scalar", "keys": [{"t": 0, "v": 0}]},
  {"name": "); int injected_by_show = 42; //", "type": "scalar", "keys": [{"t": 0, "v": 0}]},
  {"name": "escapes \\x41 \\101 ??/ \\u00e9 é", "type": "scalar", "keys": [{"t": 0, "v": 0}]}]}
JSON
run compile-hostile-names 0 "$keyrig" compile "$work/names.json" -o "$work/names.hpp" --namespace names
cat >"$work/names.cpp" <<'CPP'
#include <cstdio>
#include "names.hpp"
int main() { for (const char* n : names::channel_names) { std::printf("[%s]\n", n); } }
CPP
if c++ -std=c++20 -I"$examples/../core/include" -I"$work" "$work/names.cpp" -o "$work/names" 2>"$work/cc-err" &&
    "$work/names" >"$work/names-out"; then
    printf '[ends in a backslash \\]\n[); int injected_by_show = 42; //]\n[escapes \\x41 \\101 ??/ \\u00e9 é]\n' >"$work/names-want"
    check "the names compile back to exactly themselves, nothing injected" cmp -s "$work/names-out" "$work/names-want"
else
    ok=1
    check "the header with hostile names compiles ($(head -c 300 "$work/cc-err"))" false
fi
# 100 000 nested arrays (400 kB): refused with a position, not a stack overflow.
python3 -c 'import sys; sys.stdout.write("{\"keyrig\": 1, \"channels\": " + "[" * 100000 + "]" * 100000 + "}")' >"$work/deep.json"
for cmd in check "sample --at 0"; do
    run "deep-${cmd%% *}" 2 "$keyrig" $cmd "$work/deep.json"
    check "$cmd: deep nesting is a positioned error" stderr_has "deep.json:1:[0-9]+: /channels(/0)+: nested more than 64 levels"
    check "$cmd: nothing on stdout" empty_stdout
done
python3 -c 'import sys; sys.stdout.write("{\"keyrig_rig\": 1, \"devices\": " + "[" * 20000 + "]" * 20000 + "}")' >"$work/deep.rig.json"
run deep-rig 2 "$keyrig" check "$demo" --rig "$work/deep.rig.json"
check "a deeply nested rig is a positioned error" stderr_has "deep.rig.json:1:[0-9]+: /devices(/0)+: nested more than 64 levels"
run sim-bad-show 2 "$keyrig" sim "$work/bad.json" --out "$work/sim3"
check "an invalid show writes no report" [ ! -e "$work/sim3/report.html" ]

# The show's audio: written here by Python's wave module (an encoder independent of libsndfile).
python3 -c '
import math, struct, sys, wave
w = wave.open(sys.argv[1], "wb"); w.setnchannels(1); w.setsampwidth(2); w.setframerate(22050)
w.writeframes(b"".join(struct.pack("<h", int(9000 * math.sin(i / 10))) for i in range(33075))); w.close()
' "$work/voice.wav"
printf 'RIFF\x24\x00\x00\x00WAVEnot audio at all' >"$work/noise.wav"
audio_show() { # audio_show FILE AUDIO_JSON
    printf '{"keyrig": 1,\n "audio": %s,\n "channels": [{"name": "jaw", "type": "scalar", "keys": [{"t": 0, "v": 0}]}]}\n' "$2" >"$1"
}
audio_show "$work/with-voice.json" '{"file": "voice.wav", "offset": -0.25}'
audio_show "$work/with-missing.json" '{"file": "gone.wav"}'
audio_show "$work/with-noise.json" '{"file": "noise.wav"}'
audio_show "$work/with-number.json" '{"file": "voice.wav", "offset": "soon"}'
audio_show "$work/with-nothing.json" '{"offset": 1}'
if [ "$audio" = ON ]; then
    run check-audio 0 "$keyrig" check "$work/with-voice.json"
    check "check reports the audio's length, rate and channels" stdout_has "voice.wav: ok: 1.5 s, 22050 Hz, 1 channel"
    check "and where it starts" stdout_has "starting at -0.25 s of show time"
    run check-audio-missing 2 "$keyrig" check "$work/with-missing.json"
    check "a missing audio file is an error at /audio/file" stderr_has "with-missing.json:2:20: /audio/file: cannot open the audio .*gone.wav"
    check "nothing on stdout" empty_stdout
    run sim-audio 0 "$keyrig" sim "$work/with-voice.json" --out "$work/sim-audio"
    check "sim follows a simulated sound card" stdout_has "clock: a simulated sound card playing voice.wav"
    check "the report's first plot is the audio" sh -c "grep -o 'data-output=\"[^\"]*\"' '$work/sim-audio/report.html' | head -n 1 | grep -q audio"
    run sim-audio-speed 2 "$keyrig" sim "$work/with-voice.json" --out "$work/sim-audio2" --speed 2
    check "sim --speed with audio is refused" stderr_has "with the show's audio"
    printf '{"keyrig_rig": 1, "audio_latency_ms": 30, "devices": [{"name": "b", "type": "sim"}],\n "outputs": [{"channel": "jaw", "device": "b", "register": 1}]}\n' >"$work/jaw.rig.json"
    run play-audio-latency 2 "$keyrig" play "$work/with-voice.json" --rig "$work/jaw.rig.json" --audio-latency-ms 3000
    check "an output latency past 2 s is refused before anything moves" stderr_has "--audio-latency-ms must be 0 … 2000"
    run play-audio-no-card 3 "$keyrig" play "$work/with-voice.json" --rig "$work/jaw.rig.json" --audio-device hw:97,0
    check "no sound card is exit 3, saying what to do" stderr_has "no sound card to play the show's audio.*--no-audio"
    run play-ltc-fps 2 "$keyrig" play "$work/with-voice.json" --rig "$work/jaw.rig.json" --clock ltc --fps 23
    check "a timecode rate keyrig does not know is refused" stderr_has "--fps must be 24, 25, 29.97df or 30"
    run check-audio-noise 2 "$keyrig" check "$work/with-noise.json"
    check "a file that is not audio is an error at /audio/file" stderr_has "with-noise.json:2:20: /audio/file: cannot open the audio"
else
    run check-audio-off 0 "$keyrig" check "$work/with-voice.json"
    check "without audio support check says it did not open the audio" stdout_has "voice.wav: not opened"
fi
run check-audio-offset 2 "$keyrig" check "$work/with-number.json"
check "offset must be a number" stderr_has "with-number.json:2:43: /audio/offset: \"offset\" must be a number"
run check-audio-no-file 2 "$keyrig" check "$work/with-nothing.json"
check "audio needs a file" stderr_has "/audio: missing \"file\""

# Issue 10's findings, each as a user met it.
one_key() { printf '{"keyrig": %s, "channels": [{"name": "%s", "type": "scalar", "keys": [{"t": %s, "v": %s}, {"t": 2, "v": 0}]}]}\n' "$@"; }
one_key 1 'a\u0000b' 0 0 >"$work/nul.json"
run name-nul 2 "$keyrig" check "$work/nul.json"
check "a NUL in a channel name is refused at its name" stderr_has "nul.json:1:[0-9]+: /channels/0/name: a name may not contain control characters; character 2 is U\+0000"
check "nothing on stdout" empty_stdout
one_key 1 'tab\there' 0 0 >"$work/tab.json"
run name-tab 2 "$keyrig" check "$work/tab.json"
check "a tab in a channel name is refused" stderr_has "/channels/0/name: a name may not contain control characters; character 4 is U\+0009"
one_key 1 "$(printf 'n%.0s' $(seq 65))" 0 0 >"$work/long-name.json"
run name-long 2 "$keyrig" check "$work/long-name.json"
check "a name over 64 bytes is refused" stderr_has "a name is at most 64 bytes; this one is 65"
one_key 1.0 jaw 0 0 >"$work/version.json"
run version-1.0 0 "$keyrig" check "$work/version.json"
check '"keyrig": 1.0 is version 1' stdout_has "ok: 1 channels"
one_key 1 jaw 86400.000001 0 >"$work/late.json"
run key-too-late 2 "$keyrig" check "$work/late.json"
check "the refused time is printed exactly" stderr_has '"t" 86400.000001 is out of range \[0, 86400\]'
one_key 1 jaw 0 -0.0 >"$work/negzero.json"
run csv-negative-zero 0 "$keyrig" sample "$work/negzero.json" --at 0
check "CSV prints 0, not -0" [ "$(line 2)" = "0,0" ]
ln -s loop-b "$work/loop-a"
ln -s loop-a "$work/loop-b"
run symlink-loop 2 "$keyrig" check "$work/loop-a"
check "a symlink loop says so" stderr_has "loop-a: cannot read the show: Too many levels of symbolic links"
ln -s "$work/nowhere.json" "$work/dangling.json"
run symlink-dangling 2 "$keyrig" check "$work/dangling.json"
check "a dangling symlink says where it points" stderr_has "dangling.json: cannot read the show: it is a symbolic link to nothing"
run dev-zero 2 "$keyrig" check /dev/zero
check "a device is not a show" stderr_has "/dev/zero: cannot read the show: it is a character device, not a regular file"
mkfifo "$work/fifo"
run fifo 2 timeout 10 "$keyrig" check "$work/fifo"
check "a FIFO is refused without reading it" stderr_has "it is a named pipe \(FIFO\), not a regular file"
run unknown-command 2 "$keyrig" frobnicate
check "an unknown command is named, with the known ones" stderr_has 'unknown command "frobnicate"; the commands are check, sample'
for bad in "--rate 0" "--speed nan" "--from nan" "--loop 0"; do
    run "sim ${bad}" 2 "$keyrig" sim "$demo" $bad --out "$work/sim-bad-arg"
    check "sim $bad is refused before any work" [ ! -e "$work/sim-bad-arg" ]
done
run sim-loop-too-long 2 "$keyrig" sim "$demo" --loop 100000 --out "$work/sim-too-long"
check "more than 24 h of virtual time is refused, saying how much" stderr_has "is 300000 s of virtual time; a simulation runs at most 86400 s"
for out in /dev/null "$demo" /proc/keyrig-cannot-be-here; do
    run "sim --out $out" 2 "$keyrig" sim "$demo" --out "$out"
    check "an --out that cannot take the results is refused before the run" stderr_has "--out .*nothing was simulated"
done
printf '{"keyrig_rig": 1, "devices": [{"name": "b", "type": "sim"}],\n "outputs": [{"channel": "jaw", "device": "b", "register": 1}]}\n' >"$work/sim.rig.json"
for bad in "--rate 0" "--duration 0" "--duration -1" "--duration nan" "--from nan" "--speed nan"; do
    run "play ${bad}" 2 "$keyrig" play "$demo" --rig "$work/sim.rig.json" $bad
    check "play $bad is refused" stderr_has "keyrig: --(rate|duration|from|speed): "
done
printf '{"keyrig_rig": 1, "devices": [{"name": "b", "type": "sim"}], "outputs": [{"channel": "jaw", "device": "b", "register": 1}],\n "inputs": {"estop": {"device": "b", "line": 3, "active": "low"}}}\n' >"$work/estop.rig.json"
run play-estop-at-start 4 timeout 20 "$keyrig" play "$demo" --rig "$work/estop.rig.json" --duration 1.5 --status json
check "an e-stop active at start is said on stderr, naming the input" stderr_has 'E-STOP active \(the rig.s estop input: line 3 of device "b", active low\)'
check "and in the status line" stdout_has '"estop_input":"the rig'"'"'s estop input: line 3 of device \"b\", active low"'
check "the summary is on stderr too (exit 4)" stderr_has "keyrig play: done \(e-stop\)"
if [ "$modbus" = ON ]; then
    printf '{"keyrig_rig": 1, "devices": [{"name": "m", "type": "modbus-tcp", "host": "127.0.0.1", "port": 1, "fault_after_ms": 200}],\n "outputs": [{"channel": "jaw", "device": "m", "register": 1}]}\n' >"$work/nobody.rig.json"
    run play-no-device-json 3 "$keyrig" play "$demo" --rig "$work/nobody.rig.json" --status json
    check "exit 3 with --status json still ends with a summary line" stdout_has '{"type":"summary","state":"idle","reason":"device error","ticks":0,"exit_code":3}'
    for host in "bad host" 300.1.1.1; do
        printf '{"keyrig_rig": 1, "devices": [{"name": "m", "type": "modbus-tcp", "host": "%s"}],\n "outputs": [{"channel": "jaw", "device": "m", "register": 1}]}\n' "$host" >"$work/host.rig.json"
        run "host $host" 2 "$keyrig" check "$demo" --rig "$work/host.rig.json"
        check "a host that is neither an address nor a name is refused" stderr_has "/devices/0/host: \"host\" must be an IP address"
    done
    for host in localhost plc-1.local fd00::10; do
        printf '{"keyrig_rig": 1, "devices": [{"name": "m", "type": "modbus-tcp", "host": "%s"}],\n "outputs": [{"channel": "jaw", "device": "m", "register": 1}]}\n' "$host" >"$work/host.rig.json"
        run "host $host" 0 "$keyrig" check "$demo" --rig "$work/host.rig.json"
        check "host $host is a name or an address" stdout_has "ok"
    done
fi
printf '{"keyrig_rig": 1, "devices": [{"name": "left", "type": "sim"}, {"name": "right", "type": "sim"}],\n "outputs": [{"channel": "jaw", "device": "left", "register": 0}, {"channel": "jaw", "device": "right", "register": 0}]}\n' >"$work/two.rig.json"
run sim-same-channel-twice 0 "$keyrig" sim "$demo" --rig "$work/two.rig.json" --out "$work/sim-two"
check "each output of a shared channel has its own plot" [ -s "$work/sim-two/plots/jaw_left.svg" ] && [ -s "$work/sim-two/plots/jaw_right.svg" ]
check "and its own trace rows" grep -q ",jaw@right," "$work/sim-two/trace.csv"
# Signals: SIGHUP is the same safe stop as SIGINT; a second signal does not skip the ramp; a
# closed stdout does not kill the play.
printf '{"keyrig_rig": 1, "devices": [{"name": "b", "type": "sim"}], "outputs": [{"channel": "jaw", "device": "b", "register": 1,\n "safe": 0, "max_speed": 20}]}\n' >"$work/ramp.rig.json"
"$keyrig" play "$demo" --rig "$work/ramp.rig.json" --loop=100 >"$work/hup.out" 2>"$work/hup.err" &
player=$!
sleep 1.5
kill -HUP "$player"
sleep 0.05
kill -INT "$player"
wait "$player"
rc=$?
ok=1
current=signal-hup
check "SIGHUP then SIGINT: exit 0 after the stop ramp (exit $rc)" [ "$rc" -eq 0 ]
check "the stop was the ramp, not a kill" grep -q "keyrig play: done (stop requested)" "$work/hup.err"
run closed-stdout 0 bash -c "set -o pipefail; '$keyrig' play '$demo' --rig '$work/sim.rig.json' --status json --duration 2.5 | head -n 1"
check "a closed stdout leaves the play to its end (exit 0, not SIGPIPE)" stdout_has '"type":"status"'

# keyrig sample streams its CSV: two million rows (260 MB of text) in a few MB of memory.
run sample-streams 0 python3 -c '
import resource, subprocess, sys
n = sum(1 for _ in subprocess.Popen(sys.argv[1:], stdout=subprocess.PIPE).stdout)
print(n, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss // 1024)' "$keyrig" sample "$demo" --from 0 --to 2 --step 0.000001
check "every row came: $(cat "$work/out")" [ "$(cut -d" " -f1 "$work/out")" = 2000002 ]
check "in bounded memory (peak MB: $(cut -d" " -f2 "$work/out"), not the output's 260 MB" [ "$(cut -d" " -f2 "$work/out")" -lt 120 ]

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
