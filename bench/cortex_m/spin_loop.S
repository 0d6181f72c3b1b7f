@ kr_spin_two_instruction_loop(turns): exactly 2 instructions per turn (subs, bne), then bx lr.
@ The instruction counter's calibration (instruction_counter.hpp).
    .syntax unified
    .thumb
    .text
    .global kr_spin_two_instruction_loop
    .type kr_spin_two_instruction_loop, %function
    .thumb_func
kr_spin_two_instruction_loop:
1:  subs r0, r0, #1
    bne 1b
    bx lr
    .size kr_spin_two_instruction_loop, . - kr_spin_two_instruction_loop
