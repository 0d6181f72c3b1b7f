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
. "$(dirname "$0")/../guest/guest.sh"
guest_begin
guest_add_program "$program" program
for file in ${KR_GPIO_SIM_EXTRA:-}; do
    guest_add_program "$file"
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
$(guest_init_end KEYRIG-GPIO-SIM-RESULT)
INIT
result=0
guest_boot "$out" 1 180 KEYRIG-GPIO-SIM-RESULT || result=$?
tr -d '\r' <"$work/console.log" | grep -v '^\s*$' | sed -n '/Running main\|^== /,$p'
exit $result
