"""Hand-picked physics mutations, each run against the tests that should catch it (``make
mutation``; issue #15 item 5). A mutation "survives" when its tests still pass: a physics
error the suite would let through. Prints one line per mutation and the survivors.

Each mutation changes one physics line by a small amount (1-5 %, a sign, a factor) in a
copy of ``src/`` (the working tree is never touched) and runs the listed test files with
``-x -q`` against that copy. Usage: ``python tests/mutation/run_mutations.py [NAME ...]``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PKG = "src/stickslip"

# the random sectioned chains against the reference's own ODE (first: it must catch the chain
# mutations by itself; the issue found them passing the older solve_ivp reference)
RANDOM_CHAINS = "tests/testing/test_chain_reference.py::test_random_sectioned_chains_agree_with_the_reference"

# name: (file, old text, new text, test files or node ids)
MUTATIONS = {
    "distributed: Coulomb kinetic friction at the bit -3 %": (
        "solvers/wave_steps.py",
        "        return p[P_MUK]\n    drop = p[P_MUS] - p[P_MUK]\n    if code == 1:",
        "        return 0.97 * p[P_MUK]\n    drop = p[P_MUS] - p[P_MUK]\n    if code == 1:",
        ["tests/testing/test_wave_reference.py", "tests/solvers/test_distributed.py"],
    ),
    "distributed: Coulomb kinetic friction at the bit -10 %": (
        "solvers/wave_steps.py",
        "        return p[P_MUK]\n    drop = p[P_MUS] - p[P_MUK]\n    if code == 1:",
        "        return 0.90 * p[P_MUK]\n    drop = p[P_MUS] - p[P_MUK]\n    if code == 1:",
        ["tests/testing/test_wave_reference.py", "tests/solvers/test_distributed.py"],
    ),
    "distributed: section junction impedance +5 %": (
        "solvers/wave_steps.py",
        "w = (d1 - u2) / (jz1[j] + jz2[j])",
        "w = (d1 - u2) / (jz1[j] + 1.05 * jz2[j])",
        ["tests/solvers/test_distributed.py", "tests/testing/test_wave_reference.py"],
    ),
    "pendulum: kinetic torque in the slip equilibrium +1 %": (
        "systems/pendulum.py",
        "* self.rotary_speed - direction * self.kinetic_torque\n        ) / self.stiffness",
        "* self.rotary_speed - direction * 1.01 * self.kinetic_torque\n        ) / self.stiffness",
        ["tests/validation/test_paper.py", "tests/analysis/test_analysis.py"],
    ),
    "geometry: polar moment of area -1 %": (
        "physics/geometry.py",
        "return math.pi * (outer_diameter**4 - inner_diameter**4) / 32.0",
        "return 0.99 * math.pi * (outer_diameter**4 - inner_diameter**4) / 32.0",
        ["tests/physics/test_geometry.py", "tests/validation/test_paper.py"],
    ),
    "friction radius 2R/3 -> 0.66 R": (
        "physics/geometry.py",
        "return 2.0 * bit_radius / 3.0",
        "return 0.66 * bit_radius",
        ["tests/physics/test_geometry.py", "tests/validation/test_paper.py"],
    ),
    "critical: onset number +1 %": (
        "physics/critical.py",
        "return critical_friction_drop_number(damping_ratio) + shift",
        "return 1.01 * critical_friction_drop_number(damping_ratio) + shift",
        ["tests/physics/test_critical.py", "tests/validation/test_paper.py"],
    ),
    "chain: break-away level +5 %": (
        "solvers/events.py",
        "return self.normal_torque * max(self.law.mu_static, float(self.law.coefficient(0.0)))",
        "return 1.05 * self.normal_torque * max(self.law.mu_static, float(self.law.coefficient(0.0)))",
        [RANDOM_CHAINS, "tests/solvers/test_chain_solver.py"],
    ),
    "chain: element stiffness +5 %": (
        "systems/chain.py",
        "stiffnesses += [section.torsional_stiffness * n] * n",
        "stiffnesses += [1.05 * section.torsional_stiffness * n] * n",
        [RANDOM_CHAINS, "tests/systems/test_modes.py"],
    ),
    "chain: table damper sign flipped": (
        "systems/chain.py",
        "return np.array(([self.top.damping] if self.top.is_dof else []) + a)",
        "return np.array(([-self.top.damping] if self.top.is_dof else []) + a)",
        [RANDOM_CHAINS, "tests/testing/test_chain_reference.py"],
    ),
}


def run(name: str, spec, timeout: float = 900.0) -> tuple[str, float]:
    relative, old, new, tests = spec
    with tempfile.TemporaryDirectory(prefix="stickslip-mutant-") as folder:
        copy = Path(folder) / "src"
        shutil.copytree(ROOT / "src", copy, ignore=shutil.ignore_patterns("__pycache__"))
        target = copy / "stickslip" / relative
        text = target.read_text(encoding="utf-8")
        if text.count(old) != 1:
            return "not applied (the line moved: update the mutation)", 0.0
        target.write_text(text.replace(old, new), encoding="utf-8")
        env = {**os.environ, "PYTHONPATH": str(copy), "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
        start = time.perf_counter()
        try:
            done = subprocess.run(
                [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests],
                cwd=ROOT,
                env=env,
                capture_output=True,
                text=True,
                timeout=timeout,
            )
        except subprocess.TimeoutExpired:
            return "killed (timeout)", time.perf_counter() - start
        seconds = time.perf_counter() - start
        if done.returncode == 0:
            return "SURVIVED", seconds
        if done.returncode == 1:
            return "killed", seconds
        return f"error (pytest exit {done.returncode}): {done.stdout[-300:]}", seconds


def main(names: list[str]) -> int:
    chosen = {n: s for n, s in MUTATIONS.items() if not names or any(x in n for x in names)}
    survivors = []
    for name, spec in chosen.items():
        verdict, seconds = run(name, spec)
        print(f"{verdict:>10}  {name}  ({seconds:.0f} s; {', '.join(spec[3])})", flush=True)
        if verdict != "killed":
            survivors.append(f"{name}: {verdict}")
    print(f"\n{len(chosen) - len(survivors)} of {len(chosen)} mutations killed; survivors:")
    for line in survivors or ["none"]:
        print(f"  {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
