"""Reference oracles for tests: solve_ivp integrations of the same equations the exact solvers solve."""
