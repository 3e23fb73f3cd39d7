#!/usr/bin/env python3
"""Instructions per call of one function of hitrack_bench, counted by callgrind.

On a shared, noisy machine timings swing by tens of per cent; instruction
counts do not. This runs one benchmark (or a few) under valgrind's callgrind
with collection switched on only inside FUNCTION (a callgrind pattern, e.g.
'hitrack::TrackingController::step*' or '*HierarchyKernel<7>::compute*') and
divides the instructions collected by the calls made. The benchmarks step along
recorded runs, so the average covers every state of the run once or more.

  scripts/instructions_per_call.py build/bench/hitrack_bench \\
      --filter 'pose_posture/total$' --function 'hitrack::TrackingController::step*'

Prints "<instructions per call> <calls>" and, with --callees, the inclusive
count per call of the largest functions called inside it.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile


def parse(path, pattern):
    """Total collected Ir, and the calls into the functions matching `pattern`
    (the "calls=" lines after each "cfn=" naming one of them)."""
    total, calls, names, current = None, 0, {}, None
    with open(path) as f:
        for line in f:
            if line.startswith(("summary:", "totals:")):
                total = int(line.split()[1])
            elif line.startswith(("fn=", "cfn=")):  # "(id) name" the first time, "(id)" after
                m = re.match(r"c?fn=\((\d+)\)(?: (.*))?", line.rstrip("\n"))
                if m.group(2) is not None:
                    names[m.group(1)] = m.group(2)
                current = m.group(1) if line.startswith("cfn=") else None
            elif line.startswith("calls=") and current is not None:
                if pattern.fullmatch(names.get(current, "")):
                    calls += int(line.split()[0][len("calls="):])
                current = None
    return total, calls


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bench", help="the hitrack_bench executable")
    ap.add_argument("--filter", required=True, help="--benchmark_filter for hitrack_bench")
    ap.add_argument("--function", required=True, help="callgrind --toggle-collect pattern")
    ap.add_argument("--callees", type=int, default=0, help="list this many callees by inclusive cost")
    args = ap.parse_args()
    if not os.access(args.bench, os.X_OK):
        sys.exit(f"instructions_per_call: {args.bench} is not an executable")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "callgrind.out")
        cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
               "--collect-atstart=no", f"--toggle-collect={args.function}",
               args.bench, f"--benchmark_filter={args.filter}", "--benchmark_min_time=0.01"]
        run = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if run.returncode != 0:
            sys.exit(f"instructions_per_call: callgrind failed:\n{run.stderr[-2000:]}")
        pattern = re.compile(".*".join(re.escape(p) for p in args.function.split("*")))
        total, calls = parse(out, pattern)
        if not total or not calls:
            sys.exit("instructions_per_call: no collected calls (does the pattern match a function?)")
        print(f"{total / calls:.0f} {calls}")
        if args.callees:
            flat = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", out],
                                  capture_output=True, text=True).stdout
            rows = []
            for line in flat.splitlines():
                m = re.match(r"\s*([\d,]+) \(\s*[\d.]+%\)\s+\S*?:(.*?)(\s\[.*)?$", line)
                if m:
                    rows.append((int(m.group(1).replace(",", "")), m.group(2)))
            shown = 0
            for ir, name in rows:
                if ir >= total:
                    continue
                print(f"  {ir / calls:8.0f}  {name[:150]}")
                shown += 1
                if shown == args.callees:
                    break


if __name__ == "__main__":
    main()
