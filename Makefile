# Two entry points that work on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test lint venv clean bench

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/rapidplan-analyzer demo

# Lint and types first (fast), then the whole suite. pytest's exit code 5 (no tests collected) is a failure.
test: $(STAMP)
	$(VENV)/bin/ruff check analyzer tests bench
	$(VENV)/bin/mypy
	$(PY) -m pytest -q -p no:cacheprovider; rc=$$?; \
	  if [ $$rc -eq 5 ]; then echo "no tests ran: failing" >&2; exit 1; fi; exit $$rc

lint: $(STAMP)
	$(VENV)/bin/ruff check analyzer tests bench
	$(VENV)/bin/mypy

bench: $(STAMP)
	$(PY) bench/parse.py

clean:
	rm -rf $(VENV) build dist *.egg-info
