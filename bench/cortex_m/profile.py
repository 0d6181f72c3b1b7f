#!/usr/bin/env python3
"""Instructions by function of a bare-metal image under qemu-system-arm: where a figure of
insns_bench goes. qemu logs each translated block's instructions (in_asm) and each block it
runs (exec, with chaining off so that every run is logged); a block's runs times its length,
summed by the function its first instruction lies in, is that function's own count (callees
not included); the runs of a function's first block count its calls (a loop back to it
counts too). The log streams through a pipe: nothing is written to disk.

    bench/cortex_m/profile.py ELF [TOP] -- qemu-system-arm -M microbit ... -kernel ELF

Use it on keyrig_insns_tick_profile.elf (the tick alone): the whole benchmark image first
builds its curves in software floating point, which this trace makes very slow.
"""
import bisect
import collections
import os
import re
import subprocess
import sys
import tempfile


def symbols(elf):
    out = subprocess.run(["arm-none-eabi-nm", "-C", "-S", "--defined-only", elf],
                         capture_output=True, text=True, check=True).stdout
    table = []
    for line in out.splitlines():
        parts = line.split(" ", 3)
        if len(parts) == 4 and parts[2] in "tTwW":
            table.append((int(parts[0], 16) & ~1, int(parts[1], 16), parts[3]))
    table.sort()
    return table


def main():
    if "--" not in sys.argv or len(sys.argv) < 4:
        sys.exit(__doc__)
    split = sys.argv.index("--")
    elf = sys.argv[1]
    top = int(sys.argv[2]) if split > 2 else 40
    qemu = sys.argv[split + 1:]
    table = symbols(elf)
    starts = [s[0] for s in table]

    def name(pc):
        i = bisect.bisect_right(starts, pc) - 1
        if i >= 0 and pc < table[i][0] + max(table[i][1], 2):
            return table[i][2]
        return hex(pc)

    fifo = os.path.join(tempfile.mkdtemp(), "qemu.log")
    os.mkfifo(fifo)
    run = subprocess.Popen(qemu + ["-d", "in_asm,exec,nochain", "-D", fifo],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    length = {}  # block start -> instructions
    runs = collections.Counter()
    block = None
    insn = re.compile(r"^0x([0-9a-f]+):")
    with open(fifo) as log:
        for line in log:
            if line.startswith("Trace"):
                runs[int(line.split("[")[1].split("/")[1], 16)] += 1
                block = None
            elif line.startswith("IN:"):
                block = None
            else:
                m = insn.match(line)
                if m:
                    pc = int(m.group(1), 16)
                    if block is None:
                        block = pc
                        length[block] = 0
                    length[block] += 1
    output = run.communicate()[0].decode(errors="replace")
    by_function = collections.Counter()
    calls = collections.Counter()  # runs of the block at the function's first instruction
    entry = {s[0] for s in table}
    for pc, n in runs.items():
        by_function[name(pc)] += n * length.get(pc, 1)
        if pc in entry:
            calls[name(pc)] += n
    total = sum(by_function.values())
    print(output.strip())
    print(f"profile: {total} instructions in all (own instructions, calls, function)")
    for function, n in by_function.most_common(top):
        print(f"{n:12d} {100 * n / total:5.1f}% {calls[function]:9d}  {function[:150]}")


if __name__ == "__main__":
    main()
