#!/usr/bin/env bash
# Runs a test program inside Debian's kernel under qemu with a gpio-sim chip "keyrig-sim"
# (32 lines) at /dev/gpiochip0, and returns the program's result.
#   run.sh OUT TEST_PROGRAM [ARGS...]      (OUT: prepared by prepare.sh)
# Inside, KR_GPIO_SIM_LINES is the folder of the chip's sim_gpioN attributes.
# KR_GPIO_SIM_EXTRA (optional): more files for /test next to the program (programs among them
# get their shared libraries too), e.g. keyrig and a show for a script that runs it.
set -euo pipefail
out=$(realpath "$1")
program=$(realpath "$2")
shift 2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
extra="$work/extra"
mkdir -p "$extra/test" "$extra/lib/x86_64-linux-gnu" "$extra/lib64"
cp "$program" "$extra/test/program"
# The programs' shared libraries (same Debian as the guest's userland needs: host libraries).
for file in "$program" ${KR_GPIO_SIM_EXTRA:-}; do
    [ "$file" = "$program" ] || cp "$file" "$extra/test/"
    { ldd "$file" 2>/dev/null || true; } | awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}' | while read -r lib; do
        cp -L "$lib" "$extra$lib" 2>/dev/null || { mkdir -p "$extra$(dirname "$lib")"; cp -L "$lib" "$extra$lib"; }
    done
done
args=""
for a in "$@"; do
    args="$args '$a'"
done
cat >"$extra/init" <<INIT
#!/bin/sh
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
insmod /modules/configfs.ko
insmod /modules/gpio-sim-oot.ko
mount -t configfs configfs /sys/kernel/config
D=/sys/kernel/config/gpio-sim/keyrig
mkdir \$D \$D/bank0 \$D/bank0/line9
echo 32 > \$D/bank0/num_lines
echo keyrig-sim > \$D/bank0/label
echo START_BTN > \$D/bank0/line9/name
echo 1 > \$D/live
export KR_GPIO_SIM_LINES=/sys/devices/platform/\$(cat \$D/dev_name)/\$(cat \$D/bank0/chip_name)
cd /test
timeout 60 ./program $args
rc=\$?
echo "KEYRIG-GPIO-SIM-RESULT \$rc"
if [ \$rc -eq 0 ]; then v='\\000'; else v='\\001'; fi
printf "\$v" | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
sleep 5
INIT
chmod +x "$extra/init"
(cd "$extra" && find . | cpio -o -H newc --quiet | gzip -1 >"$work/extra.cpio.gz")
cat "$out/initramfs-base.cpio.gz" "$work/extra.cpio.gz" >"$work/initramfs.cpio.gz"
set +e
timeout 180 qemu-system-x86_64 -machine pc,accel=tcg -m 512 -smp 1 -nic none -nographic -no-reboot \
    -kernel "$out/vmlinux" -initrd "$work/initramfs.cpio.gz" -append 'console=ttyS0 panic=-1 quiet' \
    -device isa-debug-exit,iobase=0xf4,iosize=0x04 -fw_cfg name=etc/sercon-port,string=0 </dev/null \
    >"$work/console.log" 2>&1
code=$?
set -e
tr -d '\r' <"$work/console.log" | grep -v '^\s*$' | sed -n '/Running main\|^== /,$p'
marker=$(tr -d '\r' <"$work/console.log" | awk '/KEYRIG-GPIO-SIM-RESULT/{print $2}' | tail -n 1)
# isa-debug-exit: qemu exits (v << 1) | 1 — 1 for pass, 3 for fail.
if [ "$code" -eq 1 ] && [ "$marker" = "0" ]; then
    exit 0
fi
echo "gpio-sim run failed: qemu exit $code, program result '${marker:-none}'"
tr -d '\r' <"$work/console.log" | tail -n 30
exit 1
