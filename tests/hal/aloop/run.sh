#!/usr/bin/env bash
# Real ALSA for the audio lock (see ../shared/recipes/audio-aloop-qemu.md): Debian's kernel (the
# one gpio_sim/prepare.sh fetched) under qemu with the snd-aloop loopback card, whose "PCM Rate
# Shift 100000" control makes its clock run fast or slow.
#   run.sh OUT lock PROGRAM SECONDS      PROGRAM SHIFT_PPM SECONDS once per shift (+1000, 0, −1000)
#   run.sh OUT ltc PROGRAM SECONDS       PROGRAM SECONDS once (nominal card; the timecode is off)
#   run.sh OUT play KEYRIG SHOW RIG      keyrig play SHOW --rig RIG on hw:Loopback,0,0 with the card
#                                        0.1 % fast (the show's audio file: a tone made here)
#   run.sh OUT ltc-play KEYRIG GENERATOR SHOW RIG
#                                        keyrig play --clock ltc chasing, from hw:Loopback,1,0,
#                                        the timecode `GENERATOR generate 40` plays (0.1 % fast, a
#                                        1.5 s dropout at 10 s, +10 s at 30 s, then it stops;
#                                        --freewheel-ms 2000 rides out the dropout)
#   run.sh OUT serve KEYRIG SHOWS RIG    keyrig serve on hw:Loopback,0,0 (0.1 % fast), mosquitto in
#                                        the guest: plays SHOWS' tone-a, tone-b (sound) and quiet
#                                        one after another; the card's capture side is recorded and
#                                        checked here: each play's own tone, once, in order
# Prints what the guest printed and fails if a run failed.   (OUT: prepared by gpio_sim/prepare.sh)
set -euo pipefail
out=$(realpath "$1")
mode=$2
. "$(dirname "$0")/../guest/guest.sh"
guest_begin
mkdir -p "$extra/modules/sound" "$extra/usr/share"
modules=$(ls -d "$out"/root/lib/modules/*/kernel/sound)
for m in soundcore.ko core/snd.ko core/snd-timer.ko core/snd-pcm.ko core/snd-hrtimer.ko drivers/snd-aloop.ko; do
    cp "$modules/$m" "$extra/modules/sound/"
done
guest_add_program /usr/bin/amixer
cp -r /usr/share/alsa "$extra/usr/share/alsa"
guest_add_program "$(realpath "$3")" program
seconds=${4:-0}
case $mode in
serve)
    cp -r "$(realpath "$4")" "$extra/test/shows"
    cp "$(realpath "$5")" "$extra/test/rig.json"
    for p in /usr/sbin/mosquitto /usr/bin/mosquitto_pub /usr/bin/mosquitto_sub /usr/bin/arecord; do
        guest_add_program "$p"
    done
    mkdir -p "$extra/etc"
    echo 'root:x:0:0:root:/root:/bin/sh' >"$extra/etc/passwd"
    echo 'root:x:0:' >"$extra/etc/group"
    # The soundtracks: 4 s of 220 Hz (a.wav) and of 330 Hz (b.wav), 48 kHz stereo.
    python3 - "$extra/test/shows" <<'PY'
import math, struct, sys, wave
for name, hz in (("a.wav", 220), ("b.wav", 330)):
    w = wave.open(sys.argv[1] + "/" + name, "wb")
    w.setnchannels(2); w.setsampwidth(2); w.setframerate(48000)
    w.writeframes(b"".join(struct.pack("<hh", v, v) for v in (int(8000 * math.sin(2 * math.pi * hz * i / 48000)) for i in range(4 * 48000))))
    w.close()
PY
    seconds=60
    ;;
play | ltc-play)
    [ "$mode" = play ] || guest_add_program "$(realpath "$4")" generator
    show=$(realpath "${@: -2:1}")
    cp "$show" "$extra/test/show.json"
    cp "$(realpath "${@: -1}")" "$extra/test/rig.json"
    seconds=60
    ;;
esac
if [ "$mode" = play ]; then
    # The show's audio: 10 s of a 220 Hz tone, 48 kHz stereo, by Python's wave module.
    python3 - "$show" "$extra/test" <<'PY'
import json, math, struct, sys, wave
name = json.load(open(sys.argv[1]))["audio"]["file"]
w = wave.open(sys.argv[2] + "/" + name, "wb")
w.setnchannels(2); w.setsampwidth(2); w.setframerate(48000)
w.writeframes(b"".join(struct.pack("<hh", v, v) for v in (int(6000 * math.sin(2 * math.pi * 220 * i / 48000)) for i in range(480000))))
w.close()
PY
fi
cat >"$extra/init" <<INIT
#!/bin/sh
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
for m in soundcore snd snd-timer snd-pcm snd-hrtimer; do insmod /modules/sound/\$m.ko; done
insmod /modules/sound/snd-aloop.ko pcm_substreams=1
cd /test
rc=0
summary() { # the last status line of play.out, and play's stderr and exit code
    tail -n 1 play.out | sed 's/^/keyrig-play-summary: /'
    sed 's/^/keyrig-play-stderr: /' play.err
    echo "keyrig-play-exit: \$code"
    [ \$code -eq 0 ] || rc=1
}
expect() { # the summary has this text
    tail -n 1 play.out | grep -q "\$1" || { echo "keyrig-play-expected: \$1"; rc=1; }
}
case $mode in
serve)
    ./amixer -q -c Loopback cset numid=1 99900
    ./amixer -q -c Loopback cset numid=7 99900
    ip link set lo up
    printf 'listener 1883 127.0.0.1\nallow_anonymous true\npersistence false\nuser root\nlog_dest none\n' >broker.conf
    ./mosquitto -c broker.conf &
    broker=\$!
    sleep 2
    ./mosquitto_sub -h 127.0.0.1 -v -t 'keyrig/#' -W 40 >mqtt.log 2>&1 &
    sub=\$!
    ./program serve --rig rig.json --shows shows --mqtt 127.0.0.1 --name head --group stage --ha-prefix none \\
        --audio-device hw:Loopback,0,0 2>serve.err &
    serve=\$!
    for i in \$(seq 100); do grep -q 'sound on' serve.err && break; sleep 0.2; done
    # The capture side: what the card played, 8 kHz mono (plug converts from the card's 48 kHz stereo).
    ./arecord -q -D plughw:Loopback,1,0 -f S16_LE -r 8000 -c 1 -d 24 cap.wav &
    rec=\$!
    sleep 2
    pub() { ./mosquitto_pub -h 127.0.0.1 -q 1 -t keyrig/head/cmd -m "\$1"; }
    pub '{"cmd": "play", "show": "tone-a"}'
    sleep 6
    pub '{"cmd": "play", "show": "tone-b"}'
    sleep 6
    pub '{"cmd": "play", "show": "quiet"}'
    sleep 4
    kill -TERM \$serve
    wait \$serve
    code=\$?
    wait \$rec
    wait \$sub
    kill \$broker
    sed 's/^/keyrig-serve-stderr: /' serve.err
    echo "keyrig-serve-exit: \$code"
    [ \$code -eq 0 ] || rc=1
    grep -q 'sound on hw:Loopback,0,0' serve.err || { echo "keyrig-serve-expected: sound on the card"; rc=1; }
    for show in tone-a tone-b; do
        n=\$(grep '^keyrig/group/stage/position ' mqtt.log | grep -c "\"show\":\"\$show\"")
        locked=\$(grep '^keyrig/head/status ' mqtt.log | grep "\"show\":\"\$show\"" | grep -c '"locked":true')
        echo "keyrig-serve-mqtt: \$show group_positions=\$n locked_statuses=\$locked"
        [ \$n -ge 20 ] && [ \$locked -ge 2 ] || rc=1
    done
    n=\$(grep '^keyrig/group/stage/position ' mqtt.log | grep -c '"show":"quiet"')
    q=\$(grep '^keyrig/head/position ' mqtt.log | grep -c '"show":"quiet"')
    echo "keyrig-serve-mqtt: quiet group_positions=\$n own_positions=\$q"
    [ \$n -eq 0 ] && [ \$q -ge 5 ] || rc=1
    grep '^keyrig/head/status ' mqtt.log | grep '"locked":true' | tail -n 1 | sed 's/^/keyrig-serve-status: /'
    grep '^keyrig/head/status ' mqtt.log | grep '"locked":true' | grep -v '"underruns":0' | head -n 1 |
        sed 's/^/keyrig-serve-underrun: /'
    echo KEYRIG-CAPTURE-BEGIN
    base64 cap.wav
    echo KEYRIG-CAPTURE-END
    ;;
play)
    ./amixer -q -c Loopback cset numid=1 99900
    ./amixer -q -c Loopback cset numid=7 99900
    timeout 60 ./program play show.json --rig rig.json --audio-device hw:Loopback,0,0 --status json >play.out 2>play.err
    code=\$?
    summary
    expect '"clock":"audio","audio":{"locked":true,"latency_ms":20'
    expect '"underruns":0'
    ;;
ltc-play)
    timeout 90 ./program play show.json --rig rig.json --clock ltc --ltc-device hw:Loopback,1,0 \\
        --tc-start 01:00:00:00 --freewheel-ms 2000 --status json >play.out 2>play.err &
    player=\$!
    sleep 1
    ./generator generate 40 || rc=1
    wait \$player
    code=\$?
    summary
    # The timecode ran 42 s with +10 s at 30 s: it ended at 52 s of show time; the show ran on
    # for the freewheel's 2 s (which outlasts the 1.5 s dropout; the default 1 s would stop the
    # show there), then stopped with it.
    expect '"clock":"ltc","timecode":{"state":"stopped"'
    expect '"dropouts":2,"relocations":1' # the 1.5 s one and the end
    expect '"state":"done","reason":"stop requested"'
    t=\$(tail -n 1 play.out | sed 's/.*"show_time":\\([0-9.]*\\).*/\\1/')
    echo "keyrig-play-ltc: show_time_s=\$t (the timecode ended at 52 s, the freewheel adds 2 s)"
    awk -v t="\$t" 'BEGIN { exit !(t > 53.5 && t < 56) }' || rc=1
    ;;
ltc)
    timeout $((seconds + 60)) ./program $seconds || rc=1
    ;;
lock)
    for shift in +1000 0 -1000; do
        case \$shift in +1000) v=99900 ;; 0) v=100000 ;; -1000) v=100100 ;; esac
        ./amixer -q -c Loopback cset numid=1 \$v
        ./amixer -q -c Loopback cset numid=7 \$v
        timeout $((seconds + 60)) ./program \$shift $seconds || rc=1
    done
    ;;
esac
$(guest_init_end KEYRIG-ALOOP-RESULT)
INIT
result=0
# Two vCPUs: with one, the card's writer thread underran (the recipe).
guest_boot "$out" 2 $((3 * seconds + 300)) KEYRIG-ALOOP-RESULT || result=$?
tr -d '\r' <"$work/console.log" |
    grep -E "^audio-lock|^audio_lock_run|^keyrig-play|^keyrig-serve|^ltc-chase|^ltc_chase_run|^ltc-generate" || true
if [ "$mode" = serve ] && [ "$result" -eq 0 ]; then
    # What the card played, from its capture side: in 0.1 s windows, silence or a tone (its
    # frequency from its zero crossings). Each play's own soundtrack, once, in order, and silence after them.
    tr -d '\r' <"$work/console.log" | sed -n '/^KEYRIG-CAPTURE-BEGIN$/,/^KEYRIG-CAPTURE-END$/p' | sed '1d;$d' |
        base64 -d >"$work/cap.wav"
    python3 - "$work/cap.wav" <<'PY' || result=1
import array, math, sys, wave
w = wave.open(sys.argv[1])
rate = w.getframerate()
x = array.array("h", w.readframes(w.getnframes()))
step = rate // 10
kinds = []
for i in range(0, len(x) - step + 1, step):
    block = x[i:i + step]
    quarters = [math.sqrt(sum(v * v for v in block[q:q + step // 4]) / (step // 4)) for q in range(0, step, step // 4)]
    if max(quarters) < 300:
        kinds.append("-")
        continue
    if min(quarters) < 300:  # where a tone starts or ends: part sound, part silence
        kinds.append("?")
        continue
    # A pure tone: its frequency from its zero crossings (two per cycle).
    f = sum(1 for u, v in zip(block, block[1:]) if (u < 0) != (v < 0)) * 10 / 2
    kinds.append("a" if 210 <= f <= 230 else "b" if 320 <= f <= 340 else "?")
s = "".join(kinds)
a, b, other = s.count("a") / 10, s.count("b") / 10, s.count("?")
tail = len(s) - 1 - max(s.rfind("a"), s.rfind("b"))
print("serve-audio: captured %.1f s: tone_a_s=%.1f tone_b_s=%.1f other_windows=%d silence_after_s=%.1f" % (len(s) / 10, a, b, other, tail / 10))
print("serve-audio: " + s)
ok = 3.7 <= a <= 4.3 and 3.7 <= b <= 4.3 and other <= 6 and tail >= 20
ok = ok and s.find("a") > 0 and s.rfind("a") < s.find("b")  # silence, then A, then B
sys.exit(0 if ok else 1)
PY
fi
exit $result
