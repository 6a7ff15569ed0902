# Set-up and the two entry points of the README. Each target builds its own virtual
# environment (.venv) from a fresh clone; nothing else needs to be installed first.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test acceptance explore fuzz mutation bench bench-web lint docs schema ci clean chromium

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test,lint,docs]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/stickslip run tang2017 --plot demo-output --csv demo-output/timeseries.csv
	$(BIN)/stickslip map tang2017 --x wob=50kN:250kN:201 --y rpm=20:200:181 --out demo-output/map --quiet

test: $(STAMP)
	$(BIN)/python -m pytest -q

# the deep acceptance checks deselected from `make test` (marker `acceptance`, pyproject addopts):
# the full critical-WOB model ladder on the real Volve string (advise volve-f5), a few minutes of CPU
acceptance: $(STAMP)
	$(BIN)/python -m pytest -q -m acceptance tests

# hypothesis with fresh random draws (the test command's draws are fixed); SEED=N repeats a run
explore: $(STAMP)
	$(BIN)/python -m pytest -q --hypothesis-profile=dev $(if $(SEED),--hypothesis-seed=$(SEED)) \
		tests/solvers/test_chain_solver.py tests/physics/test_critical.py tests/physics/test_geometry.py \
		tests/studies/test_maps.py tests/physics/test_oscillator.py tests/testing/test_solver_vs_ivp.py

# the fault-and-fuzz campaign: 10^4 random CLI/API cases with fresh draws (SEED=N repeats one),
# counts of tracebacks, hangs, invariant violations and cases past the memory allowance
# (each case runs under RLIMIT_AS) printed at the end (tests/fuzz)
fuzz: $(STAMP)
	STICKSLIP_FUZZ_CLI=2000 STICKSLIP_FUZZ_PENDULUM=4000 STICKSLIP_FUZZ_API=4000 \
		$(BIN)/python -m pytest -q -p no:cacheprovider --hypothesis-profile=dev \
		$(if $(SEED),--hypothesis-seed=$(SEED)) tests/fuzz

# hand-picked physics mutations, each run against the tests that should catch it; lists survivors
mutation: $(STAMP)
	$(BIN)/python tests/mutation/run_mutations.py

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_simulate.py
	$(BIN)/python benchmarks/bench_critical.py
	$(BIN)/python benchmarks/bench_models.py
	$(BIN)/python benchmarks/bench_maps.py
	$(BIN)/python benchmarks/bench_regression.py
	$(BIN)/python benchmarks/bench_cli.py

# ruff (lint + format check) and the import-layer contract
lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks
	$(BIN)/lint-imports

# the API reference site (MkDocs + mkdocstrings, from the docstrings) into site/; warnings fail
docs: $(STAMP)
	$(BIN)/mkdocs build --strict --quiet

# regenerate the published JSON Schema of the case file
schema: $(STAMP)
	$(BIN)/python -c "import json; from stickslip.config.schema import case_schema; \
		open('docs/case-file.schema.json', 'w').write(json.dumps(case_schema(), indent=2) + '\n')"

# Debian's chromium for the browser tests (tests/web/test_browser.py, Playwright drives it by
# executable_path; no browser download): installed with apt-get where it is missing and this
# runs as root (CI on a fresh machine); otherwise say so, and those tests skip with the reason
chromium:
	@if command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1; then \
		echo "chromium: $$(command -v chromium || command -v chromium-browser)"; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
		(apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null) \
			&& echo "chromium: installed with apt-get" \
			|| echo "chromium could not be installed with apt-get: the browser tests will skip"; \
	else \
		echo "chromium is not installed (as root: apt-get install chromium): the browser tests will skip"; \
	fi

# the load check of the browser app (20 concurrent maps)
bench-web: $(STAMP)
	$(BIN)/python benchmarks/bench_web_load.py

# what CI runs: lint, the docs build and the test suite (with the browser tests: chromium first)
ci: chromium lint docs test

clean:
	rm -rf $(VENV) demo-output reproduction site .pytest_cache .hypothesis
