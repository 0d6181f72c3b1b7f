#!/usr/bin/env bash
# A PCA9685 on a real kernel I2C adapter (../shared/recipes/i2c-stub-qemu.md): Debian's kernel
# (the one gpio_sim/prepare.sh fetched) under qemu with i2c-dev and i2c-stub, a chip of plain
# registers at 0x40 on /dev/i2c-0. The rig is examples/rigs/pca9685-head.rig.json with only its
# "bus" changed; the show holds four 5-second plateaus (plateaus.json).
#   run.sh OUT KEYRIG EXAMPLE_RIG SHOW
# In the guest: keyrig play, the registers read back with i2c-tools' i2cdump in the middle of
# each plateau, and once after a simulated brown-out (every register back to its power-on value
# during the third plateau); then keyrig serve (mosquitto in the guest) e-stopped on MQTT.
# Here: the dumps against keyrig sim's words for the same show and rig at those show times,
# converted to counts by the data sheet's formula; MODE1, MODE2 and PRE_SCALE; the full-off bits
# after the e-stop. Prints what it compared; fails on any difference.
set -euo pipefail
out=$(realpath "$1")
keyrig=$(realpath "$2")
example_rig=$(realpath "$3")
show=$(realpath "$4")
. "$(dirname "$0")/../guest/guest.sh"
guest_begin
mkdir -p "$extra/modules/i2c" "$extra/test/shows" "$extra/etc"
drivers=$(ls -d "$out"/root/lib/modules/*/kernel/drivers/i2c)
cp "$drivers/i2c-dev.ko" "$drivers/i2c-stub.ko" "$extra/modules/i2c/"
guest_add_program "$keyrig" keyrig
for p in /usr/sbin/i2cdump /usr/sbin/i2cset /usr/sbin/mosquitto /usr/bin/mosquitto_pub /usr/bin/mosquitto_sub; do
    guest_add_program "$p"
done
echo 'root:x:0:0:root:/root:/bin/sh' >"$extra/etc/passwd"
echo 'root:x:0:' >"$extra/etc/group"
# The example rig with only its bus changed: what a user does for their own board.
sed 's|"/dev/i2c-1"|"/dev/i2c-0"|' "$example_rig" >"$work/stub.rig.json"
cmp -s "$example_rig" "$work/stub.rig.json" && { echo "the example rig has no /dev/i2c-1 bus to change"; exit 1; }
cp "$work/stub.rig.json" "$extra/test/rig.json"
cp "$show" "$extra/test/show.json"
cp "$show" "$extra/test/shows/plateaus.json"
# keyrig sim on the same show and rig: the words each channel gets, tick by tick.
"$keyrig" sim "$show" --rig "$work/stub.rig.json" --out "$work/sim" >"$work/sim.log"

cat >"$extra/init" <<'INIT'
#!/bin/sh
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
insmod /modules/i2c/i2c-dev.ko
insmod /modules/i2c/i2c-stub.ko chip_addr=0x40
cd /test
rc=0
dump() { # NAME: every register of the chip, between markers with the play's show time before
    # and after (each from the newest 1 Hz status line: up to a second behind)
    echo "KEYRIG-I2C-DUMP $1 $(show_time)"
    ./i2cdump -y 0 0x40 b
    echo "KEYRIG-I2C-END $(show_time)"
}
show_time() { # the newest status line's show time
    tail -n 1 play.out 2>/dev/null | sed -n 's/.*"show_time":\([0-9.]*\).*/\1/p'
}
wait_show_time() { # until the play's show time reaches $1 (or 40 s pass)
    i=0
    while [ $i -lt 400 ]; do
        t=$(show_time)
        if [ -n "$t" ] && awk -v t="$t" -v w="$1" 'BEGIN { exit !(t >= w) }'; then
            return 0
        fi
        sleep 0.1
        i=$((i + 1))
    done
    echo "keyrig-i2c: show time never reached $1"
    rc=1
}
./keyrig play show.json --rig rig.json --status json >play.out 2>play.err &
play=$!
wait_show_time 2.0 && dump plateau-1
wait_show_time 6.8 && dump plateau-2
wait_show_time 11.8 && dump plateau-3
# A brown-out: every register back to its power-on value, the show in the middle of a plateau.
# MODE1 last: a real chip resets all at once, and MODE1 is what keyrig reads back.
off8="0x00 0x00 0x00 0x10 0x00 0x00 0x00 0x10 0x00 0x00 0x00 0x10 0x00 0x00 0x00 0x10"
./i2cset -y 0 0x40 0x06 $off8 $off8 i # channels 0-7: 32 bytes, one I2C block write
./i2cset -y 0 0x40 0x26 $off8 $off8 i # channels 8-15
./i2cset -y 0 0x40 0xfe 0x1e
./i2cset -y 0 0x40 0x00 0x11
sleep 0.5 # keyrig reads MODE1 back ten times a second
dump after-brown-out
wait_show_time 17.0 && dump plateau-4
wait $play
code=$?
sed 's/^/keyrig-play-stderr: /' play.err
tail -n 1 play.out | sed 's/^/keyrig-play-summary: /'
echo "keyrig-play-exit: $code"
[ $code -eq 0 ] || rc=1
# The stub always answers: no transfer failed, the board never lost (the brown-out was found by
# MODE1, not by an error).
tail -n 1 play.out | grep -q '"servos":{"written":[0-9]*,"dropped":[0-9]*,"errors":0,"lost":false' ||
    { echo "keyrig-play-expected: servos without errors, not lost"; rc=1; }
# The e-stop: keyrig serve on the same rig, e-stopped on MQTT while a play runs.
ip link set lo up
printf 'listener 1883 127.0.0.1\nallow_anonymous true\npersistence false\nuser root\nlog_dest none\n' >broker.conf
./mosquitto -c broker.conf &
broker=$!
sleep 2
./keyrig serve --rig rig.json --shows shows --mqtt 127.0.0.1 --name head --ha-prefix none 2>serve.err &
serve=$!
i=0
while [ $i -lt 100 ] && ! grep -q 'serving' serve.err; do sleep 0.2; i=$((i + 1)); done
sleep 1
./mosquitto_pub -h 127.0.0.1 -q 1 -t keyrig/head/cmd -m '{"cmd": "play", "show": "plateaus", "from": 5}'
sleep 3
dump before-estop
./mosquitto_pub -h 127.0.0.1 -q 1 -t keyrig/head/cmd -m '{"cmd": "estop"}'
sleep 1
dump after-estop
kill -TERM $serve
wait $serve
code=$?
kill $broker
sed 's/^/keyrig-serve-stderr: /' serve.err
echo "keyrig-serve-exit: $code"
[ $code -eq 0 ] || rc=1
INIT
guest_init_end KEYRIG-I2C-RESULT >>"$extra/init"
result=0
guest_boot "$out" 2 300 KEYRIG-I2C-RESULT || result=$?
tr -d '\r' <"$work/console.log" >"$work/console.txt"
grep -E "^keyrig-" "$work/console.txt" || true
[ "$result" -eq 0 ] || exit "$result"

python3 - "$work/console.txt" "$work/sim/trace.csv" "$work/stub.rig.json" <<'PY'
import csv, json, sys

console, trace, rig_file = sys.argv[1:4]
rig = json.load(open(rig_file))
dev = rig["devices"][0]
osc, hz = dev.get("oscillator_hz", 25e6), dev["pwm_hz"]
prescale = round(osc / (4096 * hz)) - 1  # NXP PCA9685 data sheet, 7.3.5

# Each output's channel and whether its word is a pulse (µs) or a duty (counts).
channel_of, pulse = {}, {}
for o in rig["outputs"]:
    if "pwms" in o:
        for c, n in zip("rgb", o["pwms"]):
            channel_of[o["channel"] + "." + c], pulse[o["channel"] + "." + c] = n, False
    elif "pan" in o:
        for a in ("pan", "tilt"):
            channel_of[o["channel"] + "." + a], pulse[o["channel"] + "." + a] = o[a]["pwm"], True
    else:
        channel_of[o["channel"]], pulse[o["channel"]] = o["pwm"], not o.get("duty", False)

def expected_bytes(is_pulse, word):
    """ON_L, ON_H, OFF_L, OFF_H for a word, by the data sheet: on at count 0, off at the pulse's
    count (pulse x osc / (prescale + 1)); 0 fully off (OFF_H bit 4), a duty of 4095 fully on."""
    if word == 0:
        return [0, 0, 0, 0x10]
    count = round(word * osc / ((prescale + 1) * 1e6)) if is_pulse else word
    if not is_pulse and count >= 4095:
        return [0, 0x10, 0, 0]
    return [0, 0, count & 0xFF, count >> 8]

words = {}  # show time -> {output: word}
for row in csv.DictReader(open(trace)):
    if row["state"] == "playing":
        words.setdefault(round(float(row["show_time_s"]), 2), {})[row["output"]] = int(float(row["device"]))

dumps, name, regs = {}, None, None
for line in open(console):
    line = line.rstrip("\n")
    if line.startswith("KEYRIG-I2C-DUMP "):
        parts = line.split()
        name, regs, before = parts[1], [None] * 256, float(parts[2]) if len(parts) > 2 else None
    elif line.startswith("KEYRIG-I2C-END") and name:
        parts = line.split()
        dumps[name], name = (regs, before, float(parts[1]) if len(parts) > 1 else None), None
    elif name and len(line) > 4 and line[2] == ":" and line[:2].strip():
        base = int(line[:2], 16)
        for i, b in enumerate(line[4:4 + 47].split()):
            regs[base + i] = int(b, 16)

failures = 0
def check(what, got, want):
    global failures
    if got != want:
        failures += 1
        print("i2c-stub: MISMATCH %s: registers %s, expected %s" % (what, got, want))

# Each dump against the words in the middle of the plateau it was taken in: the show time was
# between the status before it and a second after the status after it (they come at 1 Hz), and
# that span must lie in one plateau, 1.6 s or more after its step (the envelope has settled: the
# neck's widest turn, 105° at 90°/s and 360°/s², takes 1.42 s). After the brown-out, smile
# (constant from 10 s on) can only be right if the set-up rewrote it.
for dump in ("plateau-1", "plateau-2", "plateau-3", "after-brown-out", "plateau-4"):
    if dump not in dumps or dumps[dump][1] is None or dumps[dump][2] is None:
        print("i2c-stub: no dump %s" % dump)
        failures += 1
        continue
    regs, before, after = dumps[dump]
    plateau = int(before // 5)
    if plateau != int((after + 1.0) // 5) or before - 5 * plateau < 1.6 or plateau > 3:
        print("i2c-stub: dump %s was taken between %.2f and %.2f s of show time: not within one settled "
              "plateau (the machine too slow for the test's timing)" % (dump, before, after + 1.0))
        failures += 1
        continue
    show_time = 5 * plateau + 2.5
    check(dump + " MODE1 (RESTART aside)", regs[0] & 0x7F, 0x20)
    check(dump + " MODE2", regs[1], 0x04)
    check(dump + " PRE_SCALE", regs[0xFE], prescale)
    for output, n in sorted(channel_of.items(), key=lambda kv: kv[1]):
        check("%s channel %d (%s, %s %d)" % (dump, n, output, "pulse" if pulse[output] else "duty",
                                             words[show_time][output]),
              regs[6 + 4 * n:10 + 4 * n], expected_bytes(pulse[output], words[show_time][output]))
    print("i2c-stub: %s (taken at %.1f-%.1f s): MODE1 0x%02x, PRE_SCALE %d, %d channels as keyrig sim's words "
          "at %.1f s" % (dump, before, after + 1.0, regs[0], regs[0xFE], len(channel_of), show_time))
before, after = dumps.get("before-estop", (None,))[0], dumps.get("after-estop", (None,))[0]
if before is None or after is None:
    print("i2c-stub: no e-stop dumps")
    failures += 1
else:
    moving = sum(1 for n in channel_of.values() if before[9 + 4 * n] & 0x10 == 0)
    off = sum(1 for n in channel_of.values() if after[9 + 4 * n] & 0x10 and not after[7 + 4 * n] & 0x10)
    print("i2c-stub: e-stop off: %d of %d channels full off after it (%d were on before)" %
          (off, len(channel_of), moving))
    if off != len(channel_of) or moving < 5:
        failures += 1
sys.exit(1 if failures else 0)
PY
