# Two entry points that work on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

NATIVE := $(VENV)/.native
# The compiled core (analyzer/native.py): rebuilt when a source of its packages changes. Without a C compiler
# the build fails, says so, and everything runs as plain Python.
NATIVE_SRC := $(wildcard analyzer/protocol/*.py analyzer/capture/*.py analyzer/checks/*.py) analyzer/native.py
# The tests of the compiled modules, run a second time on the pure-Python modules.
CORE_TESTS := tests/test_framer.py tests/test_inline_yaml.py tests/test_parse.py tests/test_validate.py \
	tests/test_spec.py tests/test_vectors.py tests/test_modes.py tests/test_capture.py tests/test_damaged_captures.py \
	tests/test_checks.py tests/test_checks_golden.py tests/test_checks_modes.py tests/test_checks_bounds.py

.PHONY: demo test lint venv clean bench native pure

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

$(NATIVE): $(STAMP) $(NATIVE_SRC)
	@echo "building the compiled core (mypyc, about a minute)"
	@touch $(NATIVE).new  # before the build: a source saved during it is newer, and is built next time
	@RAPIDPLAN_PURE=1 $(PY) -c 'import sys, analyzer.native as n; sys.exit(n.main(["build"]))'; rc=$$?; \
	  if [ $$rc -eq 3 ]; then echo "WARNING: no compiled core on this machine; the pure-Python modules run" \
	  "(slower, same results)" >&2; elif [ $$rc -ne 0 ]; then rm -f $(NATIVE).new; exit $$rc; fi
	@mv $(NATIVE).new $(NATIVE)

native: $(NATIVE)

# Remove the compiled core until the next `make native` (which demo, test and bench run). To run the pure
# modules with a core built, set RAPIDPLAN_PURE=1.
pure:
	find analyzer \( -name '*.so' -o -name '*.pyd' -o -name '_native.json' \) -delete
	rm -f $(NATIVE)

demo: $(NATIVE)
	$(VENV)/bin/rapidplan-analyzer demo

# Lint and types first (fast), then the whole suite. pytest's exit code 5 (no tests collected) is a failure.
# The suite runs on the compiled core when there is one, then the core's own tests run on the pure modules too.
test: $(NATIVE)
	$(VENV)/bin/ruff check analyzer tests bench
	$(VENV)/bin/mypy
	$(PY) -c 'import analyzer.native as n; n.main(["status"])'
	$(PY) -m pytest -q -p no:cacheprovider; rc=$$?; \
	  if [ $$rc -eq 5 ]; then echo "no tests ran: failing" >&2; exit 1; fi; exit $$rc
	RAPIDPLAN_PURE=1 $(PY) -m pytest -q -p no:cacheprovider $(CORE_TESTS); rc=$$?; \
	  if [ $$rc -eq 5 ]; then echo "no tests ran: failing" >&2; exit 1; fi; exit $$rc

lint: $(STAMP)
	$(VENV)/bin/ruff check analyzer tests bench
	$(VENV)/bin/mypy

bench: $(NATIVE)
	$(PY) bench/parse.py

clean: pure
	rm -rf $(VENV) build dist *.egg-info
