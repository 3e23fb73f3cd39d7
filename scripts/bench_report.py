#!/usr/bin/env python3
"""Markdown tables from a hitrack_bench JSON file (Google Benchmark).

    ./build/bench/hitrack_bench --benchmark_repetitions=5 \\
        --benchmark_report_aggregates_only=true \\
        --benchmark_out=bench.json --benchmark_out_format=json
    python3 scripts/bench_report.py bench.json

Prints the median wall time of every benchmark (grouped: control steps, model
updates, scaling, the rest) and, when BM_Scaling/n<N>/<phase> medians are
present, the exponent k of a least-squares fit cost ∝ n^k per phase.
"""
import json
import math
import re
import sys
from collections import defaultdict


def unit_factor(unit):
    return {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[unit]


def medians(data):
    """name → median wall time in µs (aggregates if present, else single runs)."""
    out = {}
    for b in data["benchmarks"]:
        name = b["name"]
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") != "median":
                continue
            name = name[: -len("_median")]
        elif any(x.get("run_type") == "aggregate" for x in data["benchmarks"]):
            continue
        name = name.replace("/manual_time", "")
        out[name] = b["real_time"] * unit_factor(b["time_unit"])
    return out


def fit_exponent(points):
    """Least squares of ln t = k ln n + c; returns k and the largest residual."""
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    k = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    c = my - k * mx
    return k, max(abs(y - (k * x + c)) for x, y in zip(xs, ys))


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: bench_report.py BENCH.json")
    with open(sys.argv[1]) as f:
        data = json.load(f)
    ctx = data.get("context", {})
    print(f"Machine: {ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz, "
          f"run {ctx.get('date', '?')}; medians of "
          f"{data['benchmarks'][0].get('repetitions', 1)} repetitions, wall time.\n")
    med = medians(data)
    groups = defaultdict(list)
    for name, t in med.items():
        key = ("control steps" if name.startswith("BM_ControlStep") else
               "model updates" if name.startswith("BM_Model") else
               "scaling" if name.startswith("BM_Scaling") else "other")
        groups[key].append((name, t))
    for key in ("control steps", "model updates", "other"):
        if not groups[key]:
            continue
        print(f"| benchmark ({key}) | median |\n|---|---:|")
        for name, t in groups[key]:
            print(f"| `{name}` | {t:.2f} µs |")
        print()
    phases = defaultdict(list)
    for name, t in groups["scaling"]:
        m = re.match(r"BM_Scaling/n(\d+)/(\w+)", name)
        if m:
            phases[m.group(2)].append((int(m.group(1)), t))
    if phases:
        ns = sorted({n for pts in phases.values() for n, _ in pts})
        names = sorted(phases)
        print("| n | " + " | ".join(f"`{p}`" for p in names) + " |")
        print("|---:|" + "---:|" * len(names))
        for n in ns:
            row = [dict(phases[p]).get(n) for p in names]
            print(f"| {n} | " + " | ".join(f"{t:.1f} µs" if t else "" for t in row) + " |")
        print()
        for p in names:
            if len(phases[p]) >= 2:
                k, res = fit_exponent(sorted(phases[p]))
                print(f"- {p}: cost ∝ n^{k:.2f} (largest residual {res:.2f} in ln)")


if __name__ == "__main__":
    main()
