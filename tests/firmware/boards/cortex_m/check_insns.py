#!/usr/bin/python3
"""Runs the Cortex-M instruction-count image under qemu (-icount shift=0 is added here) and holds
its `insns KIND NUMERIC TARGET N` lines against bench/cortex_m/budgets.txt.

Usage: check_insns.py BUDGETS TARGET -- QEMU ARGS... IMAGE

Fails (exit 1) when the image fails, when a figure the budgets list for TARGET is missing or
unlisted, or when a figure is above its CEILING. A figure over its BUDGET but within its
CEILING is reported as over budget and passes (see budgets.txt). Every line is printed, for the
suite's log."""
import subprocess
import sys


def read_budgets(path, target):
    rows = {}
    for number, line in enumerate(open(path), 1):
        line = line.split("#", 1)[0].split()
        if not line:
            continue
        if len(line) != 5:
            sys.exit(f"{path}:{number}: expected KIND NUMERIC TARGET BUDGET CEILING")
        kind, numeric, tgt, budget, ceiling = line
        if tgt == target:
            rows[(kind, numeric)] = (None if budget == "-" else int(budget), int(ceiling))
    return rows


def main():
    args = sys.argv[1:]
    split = args.index("--")
    budgets_path, target = args[:split]
    command = args[split + 1:]
    # -icount before -kernel: the image refuses to count without it.
    command = command[:-2] + ["-icount", "shift=0"] + command[-2:]
    budgets = read_budgets(budgets_path, target)
    run = subprocess.run(command, capture_output=True, text=True, timeout=900)
    output = run.stdout + run.stderr
    figures = {}
    for line in output.splitlines():
        fields = line.split()
        if fields[:1] == ["variant"]:
            print(line)
        if fields[:1] == ["insns"] and len(fields) == 5:
            figures[(fields[1], fields[2])] = int(fields[4])
            if fields[3] != target:
                print(f"FAIL: {line}: the image says target {fields[3]}, expected {target}")
                return 1
    if run.returncode != 0:
        print(output)
        print(f"FAIL: the image exited with {run.returncode}")
        return 1
    failed = False
    within = over = 0
    for key in sorted(set(figures) | set(budgets)):
        kind, numeric = key
        if key not in figures:
            print(f"FAIL: no figure for {kind} {numeric} {target} (budgets.txt lists it)")
            failed = True
            continue
        n = figures[key]
        if key not in budgets:
            print(f"FAIL: insns {kind} {numeric} {target} {n}: not in budgets.txt")
            failed = True
            continue
        budget, ceiling = budgets[key]
        line = f"insns {kind} {numeric} {target} {n}"
        if budget is not None and n <= budget:
            print(f"{line}   within budget {budget}")
            within += 1
        elif n <= ceiling:
            note = f"OVER BUDGET {budget} ({n / budget:.1f}x)" if budget is not None else "no budget"
            print(f"{line}   {note}; ceiling {ceiling}")
            over += budget is not None
        else:
            print(f"{line}   FAIL: above its ceiling {ceiling}" + (f" (budget {budget})" if budget else ""))
            failed = True
    print(f"insns-summary: {target}: {within} figures within budget, {over} over budget, "
          f"{'FAILED' if failed else 'none above its ceiling'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
