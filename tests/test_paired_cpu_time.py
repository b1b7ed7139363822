"""benchmarks.paired_cpu_time: the A/B harness the committed benchmark scripts time whole commands with.

A busy command must take more child CPU time than an idle one (the time is the child's, not the harness's), the runs
alternate A B A B, and a failing run makes the exit status 1."""
from __future__ import annotations

import sys

from benchmarks import paired_cpu_time

BUSY = [sys.executable, "-c", "sum(range(5 * 10 ** 6))"]
IDLE = [sys.executable, "-c", "pass"]


def test_busy_child_takes_more_cpu_than_an_idle_one():
    runs = paired_cpu_time.paired_runs(BUSY, IDLE, 2, timeout_s=60.0)
    assert [r.label for r in runs] == ["A", "B", "A", "B"]
    busy = [r.cpu_seconds for r in runs if r.label == "A"]
    idle = [r.cpu_seconds for r in runs if r.label == "B"]
    assert min(busy) > max(idle)
    assert all(r.exit_code == 0 and r.wall_seconds >= r.cpu_seconds * 0.5 for r in runs)
    assert "A/B per pair: median" in paired_cpu_time.summary_lines(runs)[-1]


def test_a_failing_run_fails_the_call():
    assert paired_cpu_time.main(["-n", "1", "--vs", "true", "--", sys.executable, "-c", "raise SystemExit(3)"]) == 1
