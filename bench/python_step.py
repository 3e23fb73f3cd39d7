#!/usr/bin/env python3
"""Per-call cost of TrackingController.step from Python, next to the C++ step.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_step.py \
        [--cpp-bench build/bench/hitrack_bench] [--repeats 7]

Steps the scenario's controller through the states of a recorded run (rank
changes and gate switches included, as the C++ benchmark BM_ControlStep/<s>/total
does) with step() (allocates tau) and step_into() (writes into one array),
and prints the median over the repeats of the mean time per call; with
--cpp-bench, also the C++ benchmark's median, run alternately with the Python
timings so that both see the same machine load.
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import time

import numpy as np

import hitrack

ROOT = pathlib.Path(__file__).resolve().parents[1]


def python_timings(scenario_name, repeats):
    scenario = hitrack.load_scenario(str(ROOT / f"scenarios/{scenario_name}.yaml"))
    log = scenario.run().log
    controller = hitrack.make_scenario_controller(scenario)
    states = [(float(t), np.ascontiguousarray(q), np.ascontiguousarray(qd))
              for t, q, qd in zip(log["t"], log["q"], log["qd"])]
    tau = np.zeros(scenario.dof)

    def time_calls(call):
        start = time.perf_counter()
        for t, q, qd in states:
            call(t, q, qd)
        return (time.perf_counter() - start) / len(states)

    step_into = lambda t, q, qd: controller.step_into(t, q, qd, tau)  # noqa: E731
    step = controller.step
    time_calls(step_into)  # warm-up
    return {"step_into": time_calls(step_into), "step": time_calls(step)}


def cpp_timing(bench, scenario_name):
    out = subprocess.run(
        [bench, f"--benchmark_filter=^BM_ControlStep/{scenario_name}/total$",
         "--benchmark_format=json", "--benchmark_min_time=0.5"],
        check=True, capture_output=True, text=True).stdout
    runs = [b for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]
    assert runs[0]["time_unit"] == "ns"
    return runs[0]["real_time"] * 1e-9


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="fig6")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--cpp-bench", help="path of hitrack_bench (Release build)")
    args = parser.parse_args()
    samples = {"step_into": [], "step": [], "C++ step": []}
    for k in range(args.repeats):
        for name, value in python_timings(args.scenario, 1).items():
            samples[name].append(value)
        if args.cpp_bench:
            samples["C++ step"].append(cpp_timing(args.cpp_bench, args.scenario))
        print(f"repeat {k + 1}/{args.repeats} done", flush=True)
    print(f"{args.scenario}: median over {args.repeats} repeats of the mean time per call")
    medians = {name: statistics.median(v) for name, v in samples.items() if v}
    for name, value in medians.items():
        line = f"  {name:10s} {value * 1e6:8.2f} us"
        if "C++ step" in medians and name != "C++ step":
            line += f"   ({value / medians['C++ step']:.2f} x the C++ step, " \
                    f"+{(value - medians['C++ step']) * 1e6:.2f} us)"
        print(line)


if __name__ == "__main__":
    main()
