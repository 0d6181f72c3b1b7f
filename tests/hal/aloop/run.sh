#!/usr/bin/env bash
# Real ALSA for the audio lock (see ../shared/recipes/audio-aloop-qemu.md): Debian's kernel (the
# one gpio_sim/prepare.sh fetched) under qemu with the snd-aloop loopback card, whose "PCM Rate
# Shift 100000" control makes its clock run fast or slow.
#   run.sh OUT lock PROGRAM SECONDS      PROGRAM SHIFT_PPM SECONDS once per shift (+1000, 0, −1000)
#   run.sh OUT ltc PROGRAM SECONDS       PROGRAM SECONDS once (nominal card; the timecode is off)
#   run.sh OUT play KEYRIG SHOW RIG      keyrig play SHOW --rig RIG on hw:Loopback,0,0 with the card
#                                        0.1 % fast (the show's audio file: a tone made here)
# Prints what the guest printed and fails if a run failed.   (OUT: prepared by gpio_sim/prepare.sh)
set -euo pipefail
out=$(realpath "$1")
mode=$2
program=$(realpath "$3")
seconds=${4:-0}
if [ "$mode" = play ]; then
    show=$(realpath "$4")
    rig=$(realpath "$5")
    seconds=60
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
extra="$work/extra"
mkdir -p "$extra/test" "$extra/modules/sound" "$extra/usr/share"
modules=$(ls -d "$out"/root/lib/modules/*/kernel/sound)
for m in soundcore.ko core/snd.ko core/snd-timer.ko core/snd-pcm.ko core/snd-hrtimer.ko drivers/snd-aloop.ko; do
    cp "$modules/$m" "$extra/modules/sound/"
done
cp "$program" "$extra/test/program"
if [ "$mode" = play ]; then
    cp "$show" "$extra/test/show.json"
    cp "$rig" "$extra/test/rig.json"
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
cp /usr/bin/amixer "$extra/test/amixer"
cp -r /usr/share/alsa "$extra/usr/share/alsa"
for file in "$program" /usr/bin/amixer; do
    { ldd "$file" 2>/dev/null || true; } | awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}' | while read -r lib; do
        mkdir -p "$extra$(dirname "$lib")"
        cp -L "$lib" "$extra$lib"
    done
done
cat >"$extra/init" <<INIT
#!/bin/sh
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
for m in soundcore snd snd-timer snd-pcm snd-hrtimer; do insmod /modules/sound/\$m.ko; done
insmod /modules/sound/snd-aloop.ko pcm_substreams=1
cd /test
rc=0
if [ $mode = play ]; then
    ./amixer -q -c Loopback cset numid=1 99900
    ./amixer -q -c Loopback cset numid=7 99900
    timeout 60 ./program play show.json --rig rig.json --audio-device hw:Loopback,0,0 --status json >play.out 2>play.err
    code=\$?
    tail -n 1 play.out | sed 's/^/keyrig-play-summary: /'
    sed 's/^/keyrig-play-stderr: /' play.err
    echo "keyrig-play-exit: \$code"
    [ \$code -eq 0 ] || rc=1
    tail -n 1 play.out | grep -q '"clock":"audio","audio":{"locked":true,"latency_ms":20' || rc=1
    tail -n 1 play.out | grep -q '"underruns":0' || rc=1
elif [ $mode = ltc ]; then
    timeout $((seconds + 60)) ./program $seconds || rc=1
else
    for shift in +1000 0 -1000; do
        case \$shift in +1000) v=99900 ;; 0) v=100000 ;; -1000) v=100100 ;; esac
        ./amixer -q -c Loopback cset numid=1 \$v
        ./amixer -q -c Loopback cset numid=7 \$v
        timeout $((seconds + 60)) ./program \$shift $seconds || rc=1
    done
fi
echo "KEYRIG-ALOOP-RESULT \$rc"
if [ \$rc -eq 0 ]; then v='\\000'; else v='\\001'; fi
printf "\$v" | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
sleep 5
INIT
chmod +x "$extra/init"
(cd "$extra" && find . | cpio -o -H newc --quiet | gzip -1 >"$work/extra.cpio.gz")
cat "$out/initramfs-base.cpio.gz" "$work/extra.cpio.gz" >"$work/initramfs.cpio.gz"
set +e
# Two vCPUs: with one, the card's writer thread underran (the recipe).
timeout $((3 * seconds + 300)) qemu-system-x86_64 -machine pc,accel=tcg -m 512 -smp 2 -nic none -nographic -no-reboot \
    -kernel "$out/vmlinux" -initrd "$work/initramfs.cpio.gz" -append 'console=ttyS0 panic=-1 quiet' \
    -device isa-debug-exit,iobase=0xf4,iosize=0x04 -fw_cfg name=etc/sercon-port,string=0 </dev/null \
    >"$work/console.log" 2>&1
code=$?
set -e
tr -d '\r' <"$work/console.log" | grep -E "^audio-lock|^audio_lock_run|^keyrig-play|^ltc-chase|^ltc_chase_run" || true
marker=$(tr -d '\r' <"$work/console.log" | awk '/KEYRIG-ALOOP-RESULT/{print $2}' | tail -n 1)
if [ "$code" -eq 1 ] && [ "$marker" = "0" ]; then
    exit 0
fi
echo "aloop run failed: qemu exit $code, result '${marker:-none}'"
tr -d '\r' <"$work/console.log" | tail -n 30
exit 1
