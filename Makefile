# Two commands: `make run` (set up + main job on the built-in default) and `make test` (set up + tests).
VENV ?= .venv
PY := $(VENV)/bin/python
PYTHON ?= python3

.PHONY: setup run test test-fast lint bench catalog lock clean

setup: $(VENV)/.installed

# requirements.lock: the exact versions the output hashes were recorded with (tools/lock.py; `make lock` renews it)
$(VENV)/.installed: pyproject.toml requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	@# what the flight-dynamics kernels need comes first: they compile (`aircraftverse compile`, once per
	@# machine, else the first build does it) while torch (first and pinned: the CPU wheel, see pyproject's
	@# learn extra) and the rest install; --no-compile: Python writes the bytecode of what is imported when it is
	@# first imported, instead of pip compiling every installed file up front (install 119 s -> 64 s)
	$(PY) -m pip install -q --no-compile $$($(PY) tools/lock.py constraints) numpy numba scipy manifold3d
	$(PY) -m pip install -q --no-compile --no-deps -e .
	trap 'kill $$compiling 2>/dev/null' INT TERM; $(VENV)/bin/aircraftverse compile & compiling=$$!; \
	$(PY) -m pip install -q --no-compile torch==2.13.0 && \
	$(PY) -m pip install -q --no-compile $$($(PY) tools/lock.py constraints) -e '.[all,dev]'; installed=$$?; \
	wait $$compiling && exit $$installed
	touch $@

run: setup
	$(VENV)/bin/aircraftverse build --n 200 --seed 0 --out dataset --resume

test: setup
	$(PY) -m pytest -q

# the development tier: everything but the tests marked slow (dataset builds, searches, the browser, the
# output hashes and the portability runs); `make test` (what CI runs) is the whole suite
test-fast: setup
	$(PY) -m pytest -q -m "not slow"

lint: setup
	$(VENV)/bin/ruff check src tests benchmarks tools

bench: setup
	for b in benchmarks/bench_*.py; do $(PY) $$b || exit 1; done

# Rebuild the committed catalog files from ../shared/data (needs ../shared).
catalog: setup
	$(PY) tools/build_catalog.py

# Renew requirements.lock: the newest versions pyproject.toml allows, resolved in a scratch venv; then `make test`
# (re-record the output hashes in the same commit if the new versions changed output bytes).
lock:
	rm -rf .venv-lock
	$(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install -q --upgrade pip
	.venv-lock/bin/python -m pip install -q --no-compile torch==2.13.0
	.venv-lock/bin/python -m pip install -q -e '.[all,dev]'
	.venv-lock/bin/python tools/lock.py write
	rm -rf .venv-lock

clean:
	rm -rf $(VENV) demo_out dataset .pytest_cache
