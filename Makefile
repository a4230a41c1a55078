# symfish — the two commands a new user needs: `make demo` and `make test`.
# Both create .venv and install what they need; a second run reuses it.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
RUNTIME := $(VENV)/.runtime-stamp
STAMP   := $(VENV)/.installed-stamp
APT_PACKAGES := gcc-avr avr-libc binutils-avr simavr libsimavr-dev socat clang avrdude
DEMO_DIR ?= demo-output

.PHONY: demo test docs venv apt bench firmware clean

# The runtime only (what `make demo` needs), then the test tools on top (`make test`).
$(RUNTIME): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e .
	@touch $(RUNTIME)

$(STAMP): $(RUNTIME)
	$(PY) -m pip install -q -e '.[test]'
	@touch $(STAMP)

venv: $(STAMP)

# System packages for the firmware build and simulation tests (Debian).
apt:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  SUDO=""; [ "$$(id -u)" = 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -q && $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -q $$missing; \
	fi

demo: $(RUNTIME)
	$(VENV)/bin/symfish demo --out $(DEMO_DIR)

# The whole suite, one test file per worker process (pytest-xdist; a file's module fixtures
# are built once), as many workers as cores, at most 4, the longest files first (tests/conftest.py
# orders them; --no-loadscope-reorder keeps that order). The notebooks run once, two at a time,
# in tests/test_docs.py's build of the site.
test: $(STAMP) apt
	$(PY) -m pytest tests -n auto --maxprocesses 4 --dist loadfile --no-loadscope-reorder

# The documentation site (docs/, Sphinx): executes the notebooks, warnings are errors.
docs: $(STAMP)
	$(PY) -m sphinx -b html -W --keep-going -n docs docs/_build/html

bench: $(STAMP)
	$(PY) -m pip install -q -e '.[bench]'
	@for b in benchmarks/bench_*.py; do echo "# $$b"; $(PY) $$b || exit 1; done

firmware: apt
	$(MAKE) -C codegen/firmware

clean:
	rm -rf $(VENV) $(DEMO_DIR) .pytest_cache build *.egg-info docs/_build
