"""No slowdown: this tree against an earlier commit, same workloads, same machine, same run.

The earlier commit (default: 89b3f18, main before the #9 restructuring) is checked out into
a temporary git worktree; each workload runs in a fresh subprocess of this interpreter with
``PYTHONPATH`` pointing at one tree or the other, the two trees interleaved, BLAS pinned to
one thread, and the CPU time of the workload alone (``time.process_time`` around it, after
the imports and a warm-up call) measured; the best of ``--repeat`` is kept and the ratio
new / old printed (below 1: faster now).

    python benchmarks/bench_regression.py [--base REF] [--repeat 5]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: name -> Python statements timed (public API common to both trees); SETUP runs first.
SETUP = "import stickslip as ss\nfrom stickslip.models import build_model\ncase = ss.load_case('tang2017')\n"
WORKLOADS = {
    "pendulum 1000 s + analyse": "ss.analyse(ss.simulate(case.pendulum(), 1000.0))",
    "critical WOB (closed form) x 1000": "for _ in range(1000):\n    case.critical_wob()",
    "case.replace(wob=...) x 1000": "for _ in range(1000):\n    case.replace(wob=150e3)",
    "lumped 50, Coulomb, 60 s": "build_model(case.replace(model='lumped', elements=50)).simulate()",
    "lumped 10, Stribeck, rigid BHA, 60 s": (
        "build_model(case.replace(model='lumped', elements=10, bha='rigid', friction_law='stribeck',"
        " friction_reference_speed=2.0)).simulate()"
    ),
    "distributed 10 m, 60 s + summary": ("m = build_model(case.replace(model='distributed')); m.summary(m.simulate())"),
    "map 300 x 300, closed form": "ss.sweep('tang2017', x='wob=50kN:250kN:300', y='rpm=20:200:300')",
}

_RUNNER = """
import json, sys, time
from threadpoolctl import threadpool_limits
threadpool_limits(1)
{setup}
def work():
{body}
work()  # warm-up (imports inside, caches)
times = []
for _ in range({inner}):
    start = time.process_time()
    work()
    times.append(time.process_time() - start)
print(json.dumps(min(times)))
"""


def _time(tree: Path, statement: str, inner: int) -> float:
    body = "\n".join("    " + line for line in statement.splitlines())
    code = _RUNNER.format(setup=SETUP, body=body, inner=inner)
    env = {**os.environ, "PYTHONPATH": str(tree / "src"), "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tree)
    if out.returncode:
        raise RuntimeError(f"{tree}: {statement}\n{out.stderr}")
    return float(json.loads(out.stdout.strip().splitlines()[-1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default="89b3f18", help="git ref of the earlier tree")
    parser.add_argument("--repeat", type=int, default=5, help="interleaved rounds (best kept)")
    parser.add_argument("--inner", type=int, default=3, help="timed calls per subprocess (best kept)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(old), args.base], check=True)
        try:
            print(f"CPU time, best of {args.repeat} rounds x {args.inner} calls; base {args.base}, new = this tree")
            print(f"{'workload':40s} {'base [s]':>10s} {'new [s]':>10s} {'new/base':>9s}")
            for name, statement in WORKLOADS.items():
                base_times, new_times = [], []
                for _ in range(args.repeat):
                    base_times.append(_time(old, statement, args.inner))
                    new_times.append(_time(ROOT, statement, args.inner))
                b, n = min(base_times), min(new_times)
                print(f"{name:40s} {b:10.4f} {n:10.4f} {n / b:9.3f}")
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)], check=False)


if __name__ == "__main__":
    main()
