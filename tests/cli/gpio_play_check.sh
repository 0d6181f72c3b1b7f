#!/bin/sh
# keyrig play against a real kernel GPIO chip (gpio-sim), run inside the VM by
# tests/hal/gpio_sim/run.sh next to keyrig and the example show and rig
# (examples/eyes-and-valve.json, examples/rigs/gpio-led-valve-board.json).
# Lines 17 (left eye), 27 (right eye) and 22 (smile valve) are outputs, read back through the
# simulator's sysfs; line 5 is the start button and line 6 the e-stop loop (active low), driven
# through their `pull`.
L=$KR_GPIO_SIM_LINES
fail() { echo "FAIL: $*"; cat run.err 2>/dev/null; exit 1; }
val() { cat "$L/sim_gpio$1/value"; }
# Waits (up to 60 s) until keyrig has printed its first status line: its lines are requested.
wait_started() {
    n=0
    while ! grep -q '"type":"status"' "$1" 2>/dev/null; do
        usleep 100000
        n=$((n + 1))
        [ $n -lt 600 ] || fail "keyrig did not start"
    done
}

echo "== start on the button, play, then the lines' safe levels"
echo pull-down > "$L/sim_gpio5/pull"
echo pull-up > "$L/sim_gpio6/pull"
./keyrig play eyes-and-valve.json --rig gpio-led-valve-board.json --status json --duration 8 > run.json 2> run.err &
pid=$!
wait_started run.json
usleep 300000
[ "$(val 17)" = 0 ] || fail "left eye driven before the start button"
[ "$(val 22)" = 0 ] || fail "valve driven before the start button"
echo pull-up > "$L/sim_gpio5/pull"       # press start
usleep 1000000                             # ≈ 1 s into the show: eyes on (0.5 … 2.5 s), valve on
[ "$(val 17)" = 1 ] || fail "left eye not on 1 s into the show"
[ "$(val 22)" = 1 ] || fail "valve not on 1 s into the show"
[ "$(val 27)" = 1 ] || fail "right eye not on 1 s into the show"
usleep 2500000                             # ≈ 3.5 s: eyes off again, valve still on
[ "$(val 17)" = 0 ] || fail "left eye not off 3.5 s into the show"
[ "$(val 27)" = 0 ] || fail "right eye not off 3.5 s into the show"
wait $pid
rc=$?
[ $rc = 0 ] || fail "keyrig play exited $rc, expected 0"
grep '"type":"summary"' run.json || fail "no summary line"
grep -q '"reason":"stop requested"' run.json || fail "the --duration stop is not in the summary"
grep -q '"pins":{"written":[1-9]' run.json || fail "no frames written to the chip"
[ "$(val 22)" = 0 ] || fail "valve not back at its safe level (off) after the stop"

echo "== e-stop: the loop opens mid-show; the eyes go off at once, the valve holds, exit 4"
echo pull-down > "$L/sim_gpio5/pull"
./keyrig play eyes-and-valve.json --rig gpio-led-valve-board.json --status json --duration 6 > run2.json 2> run.err &
pid=$!
wait_started run2.json
echo pull-up > "$L/sim_gpio5/pull"
usleep 1000000
[ "$(val 17)" = 1 ] || fail "left eye not on before the e-stop"
echo pull-down > "$L/sim_gpio6/pull"    # the e-stop loop opens
usleep 200000
[ "$(val 17)" = 0 ] || fail "left eye (estop: off) still on 200 ms after the e-stop"
[ "$(val 22)" = 1 ] || fail "valve (estop: hold) did not hold"
echo pull-up > "$L/sim_gpio6/pull"      # closed again: still latched (no reset line)
usleep 300000
[ "$(val 17)" = 0 ] || fail "the e-stop did not stay latched"
wait $pid
rc=$?
[ $rc = 4 ] || fail "keyrig play exited $rc after an e-stop, expected 4"
grep '"type":"summary"' run2.json
grep -q '"state":"done","reason":"e-stop"' run2.json || fail "the summary does not report the e-stop"
echo "PASS"
