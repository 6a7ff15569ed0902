"""Benchmark: start-up of the ``stickslip`` command, as a ratio to ``python -c pass``.

Each command runs as a fresh subprocess (a cold interpreter, warm file cache), best of N,
the three commands interleaved so a busy machine slows them alike:

* ``python -c pass`` -- the floor: the interpreter alone;
* ``stickslip --help`` -- typer's help, no library work;
* ``stickslip critical`` -- the default case's exact critical WOB (a ~3 us computation).

Target (issue #9): both commands under 0.5 s wall on an idle machine.

    python benchmarks/bench_cli.py [--repeat 10]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time

COMMANDS = {
    "python -c pass": [sys.executable, "-c", "pass"],
    "stickslip --help": [sys.executable, "-m", "stickslip", "--help"],
    "stickslip critical": [sys.executable, "-m", "stickslip", "critical"],
}


def wall_time(command: list[str]) -> float:
    """Wall time [s] of one run of ``command``, output discarded; it must succeed."""
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=10, help="runs of each command (best is kept)")
    args = parser.parse_args()
    best = dict.fromkeys(COMMANDS, float("inf"))
    for _ in range(args.repeat):
        for name, command in COMMANDS.items():
            best[name] = min(best[name], wall_time(command))
    floor = best["python -c pass"]
    print(f"CLI start-up, best of {args.repeat} (interleaved subprocesses):")
    for name, seconds in best.items():
        print(f"  {name:20s} {seconds * 1e3:8.1f} ms   {seconds / floor:6.1f} x python -c pass")


if __name__ == "__main__":
    main()
