"""Print the fuzz counts at the end of a session that ran the fuzz tests."""

from .harness import COUNTS, EXAMPLES


def pytest_terminal_summary(terminalreporter):
    if not COUNTS:
        return
    write = terminalreporter.write_line
    write("")
    write(
        f"fuzz: {COUNTS['cases']} cases (CLI {COUNTS['cases cli']}, pendulum {COUNTS['cases pendulum']}, "
        f"API {COUNTS['cases api']}): {COUNTS['traceback']} tracebacks (undocumented exceptions), "
        f"{COUNTS['hang']} hangs, {COUNTS['violation']} invariant violations, "
        f"{COUNTS['memory']} past the memory allowance"
    )
    for line in EXAMPLES:
        write(f"  {line}")
