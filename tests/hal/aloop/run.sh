#!/usr/bin/env bash
# Real ALSA for the audio lock (see ../shared/recipes/audio-aloop-qemu.md): Debian's kernel (the
# one gpio_sim/prepare.sh fetched) under qemu with the snd-aloop loopback card, whose "PCM Rate
# Shift 100000" control makes its clock run fast or slow. Runs PROGRAM SHIFT_PPM SECONDS once
# per shift (+1000, 0, −1000 ppm), prints what it printed, and fails if any run failed.
#   run.sh OUT PROGRAM SECONDS        (OUT: prepared by gpio_sim/prepare.sh)
set -euo pipefail
out=$(realpath "$1")
program=$(realpath "$2")
seconds=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
extra="$work/extra"
mkdir -p "$extra/test" "$extra/modules/sound" "$extra/usr/share"
modules=$(ls -d "$out"/root/lib/modules/*/kernel/sound)
for m in soundcore.ko core/snd.ko core/snd-timer.ko core/snd-pcm.ko core/snd-hrtimer.ko drivers/snd-aloop.ko; do
    cp "$modules/$m" "$extra/modules/sound/"
done
cp "$program" "$extra/test/program"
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
for shift in +1000 0 -1000; do
    case \$shift in +1000) v=99900 ;; 0) v=100000 ;; -1000) v=100100 ;; esac
    ./amixer -q -c Loopback cset numid=1 \$v
    ./amixer -q -c Loopback cset numid=7 \$v
    timeout $((seconds + 60)) ./program \$shift $seconds || rc=1
done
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
tr -d '\r' <"$work/console.log" | grep -E "^audio-lock|^audio_lock_run" || true
marker=$(tr -d '\r' <"$work/console.log" | awk '/KEYRIG-ALOOP-RESULT/{print $2}' | tail -n 1)
if [ "$code" -eq 1 ] && [ "$marker" = "0" ]; then
    exit 0
fi
echo "aloop run failed: qemu exit $code, result '${marker:-none}'"
tr -d '\r' <"$work/console.log" | tail -n 30
exit 1
