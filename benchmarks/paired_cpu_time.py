"""Paired A/B timing of two whole commands: A and B run alternately (A B A B ...), each as a child process, and the
child's CPU time (user + system, from os.wait4's resource usage), wall time and peak resident memory are recorded.
On a shared, noisy machine the ratio A/B of each pair is steadier than either time: the pairs see the same load.

    /usr/bin/python3 -m benchmarks.paired_cpu_time -n 3 --vs 'COMMAND_B' -- COMMAND_A ...

Prints one row per run and the medians, with the per-pair CPU ratio's median and range. Exit status: 0 when every
run exited 0, else 1 (the failing runs are marked).
"""
from __future__ import annotations

import argparse
import os
import shlex
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass


@dataclass(frozen=True)
class RunTime:
    label: str
    cpu_seconds: float
    wall_seconds: float
    peak_mib: float
    exit_code: int


def timed_run(label: str, command: list[str], timeout_s: float) -> RunTime:
    """One child run: its CPU time (user + system, children of it included once they are waited for), wall time
    and peak resident set (ru_maxrss, KiB on Linux)."""
    start = time.perf_counter()
    process = subprocess.Popen(command)
    deadline = start + timeout_s
    while True:
        pid, status, usage = os.wait4(process.pid, os.WNOHANG)
        if pid:
            break
        if time.perf_counter() > deadline:
            process.kill()
            pid, status, usage = os.wait4(process.pid, 0)
            break
        time.sleep(0.05)
    return RunTime(label, usage.ru_utime + usage.ru_stime, time.perf_counter() - start, usage.ru_maxrss / 1024.0,
                   os.waitstatus_to_exitcode(status))


def paired_runs(command_a: list[str], command_b: list[str], pairs: int, timeout_s: float) -> list[RunTime]:
    runs = []
    for _ in range(pairs):
        runs.append(timed_run("A", command_a, timeout_s))
        runs.append(timed_run("B", command_b, timeout_s))
    return runs


def summary_lines(runs: list[RunTime]) -> list[str]:
    lines = ["| run | cpu s | wall s | peak MiB | exit |", "|---|---|---|---|---|"]
    lines += [f"| {r.label} | {r.cpu_seconds:.2f} | {r.wall_seconds:.2f} | {r.peak_mib:.0f} | {r.exit_code} |"
              for r in runs]
    a = [r for r in runs if r.label == "A"]
    b = [r for r in runs if r.label == "B"]
    ratios = [x.cpu_seconds / y.cpu_seconds for x, y in zip(a, b)]
    lines.append(f"median cpu A {statistics.median(r.cpu_seconds for r in a):.2f} s, "
                 f"B {statistics.median(r.cpu_seconds for r in b):.2f} s; "
                 f"A/B per pair: median {statistics.median(ratios):.3f} (min {min(ratios):.3f}, max {max(ratios):.3f})")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-n", "--pairs", type=int, default=3, help="A/B pairs to run (default 3)")
    parser.add_argument("--vs", required=True, help="command B, one string split as a shell splits it")
    parser.add_argument("--timeout", type=float, default=3600.0, help="seconds before a run is killed")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="command A (after --)")
    args = parser.parse_args(argv)
    command_a = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command_a:
        parser.error("give command A after --")
    if args.pairs < 1:
        parser.error("-n must be at least 1")
    runs = paired_runs(command_a, shlex.split(args.vs), args.pairs, args.timeout)
    print("\n".join(summary_lines(runs)), flush=True)
    return 0 if all(r.exit_code == 0 for r in runs) else 1


if __name__ == "__main__":
    sys.exit(main())
