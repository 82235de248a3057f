# Two entry points that work on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

# The wheel, as `pip install .` builds it: with the compiled core (setup.py, mypyc) where there is a C compiler,
# else pure Python. Installed into a venv of its own, where the suite runs against it; .venv stays the editable
# dev loop (pure modules: an edit takes effect at once).
WHEEL_VENV := .venv-wheel
WPY := $(WHEEL_VENV)/bin/python
NATIVE := $(WHEEL_VENV)/.wheel
WHEEL_SRC := $(wildcard analyzer/*.py analyzer/*/*.py analyzer/*/*.c analyzer/*/*/* analyzer/*/*/*/* rules/*.yaml \
	docs/*.md) \
	setup.py pyproject.toml
# The suite runs from here, where `tests` is found but `analyzer` is not: it is imported from the installed wheel.
WHEEL_RUN := build/wheel-test
# The tests of the compiled modules, run a second time on the pure-Python modules; and the proxy's, which then
# forwards from asyncio (with no C at all) rather than with its C relay.
CORE_TESTS := tests/test_framer.py tests/test_inline_yaml.py tests/test_parse.py tests/test_validate.py \
	tests/test_spec.py tests/test_vectors.py tests/test_modes.py tests/test_capture.py tests/test_damaged_captures.py \
	tests/test_checks.py tests/test_checks_golden.py tests/test_checks_modes.py tests/test_checks_bounds.py \
	tests/test_checks_gaps.py \
	tests/test_proxy.py tests/test_proxy_reliability.py

.PHONY: demo test lint venv clean bench native

$(STAMP): pyproject.toml setup.py
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	@# compiled files an in-place build of an older checkout left: they would hide the sources beside them
	find analyzer \( -name '*.so' -o -name '*.pyd' -o -name '_native.json' \) -delete
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

$(WHEEL_VENV)/.venv: pyproject.toml
	rm -rf $(WHEEL_VENV)
	$(PYTHON) -m venv $(WHEEL_VENV)
	$(WPY) -m pip install --quiet --upgrade pip
	touch $@

# Build the wheel (the compiled core: a minute or more) and install it, with its test extra, into the clean venv.
$(NATIVE): $(STAMP) $(WHEEL_VENV)/.venv $(WHEEL_SRC)
	@echo "building the wheel with the compiled core (mypyc; a few minutes on a slow machine)"
	@touch $@.new  # before the build: a source saved during it is newer, and is built next time
	rm -rf dist
	$(PY) -m pip wheel --no-deps --quiet -w dist .
	$(WPY) -m pip install --quiet --force-reinstall --no-deps dist/*.whl
	$(WPY) -m pip install --quiet "$$(ls dist/*.whl)[test]"
	@mv $@.new $@

native: $(NATIVE)

demo: $(NATIVE)
	$(WHEEL_VENV)/bin/rapidplan-analyzer demo

# Lint and types first (fast), then the whole suite against the installed wheel (the compiled core when this
# machine has a C compiler), then the core's own tests again on the pure modules of the same install
# (RAPIDPLAN_PURE=1). pytest's exit code 5 (no tests collected) is a failure.
PYTEST := ../../$(WPY) -m pytest -c ../../pyproject.toml --rootdir ../.. -q -p no:cacheprovider
test: $(STAMP) $(NATIVE)
	$(VENV)/bin/ruff check analyzer tests bench setup.py
	$(VENV)/bin/mypy
	$(WHEEL_VENV)/bin/rapidplan-analyzer --version
	mkdir -p $(WHEEL_RUN) && ln -sfn ../../tests $(WHEEL_RUN)/tests
	cd $(WHEEL_RUN) && $(PYTEST); rc=$$?; \
	  if [ $$rc -eq 5 ]; then echo "no tests ran: failing" >&2; exit 1; fi; exit $$rc
	cd $(WHEEL_RUN) && RAPIDPLAN_PURE=1 $(PYTEST) $(CORE_TESTS); rc=$$?; \
	  if [ $$rc -eq 5 ]; then echo "no tests ran: failing" >&2; exit 1; fi; exit $$rc

lint: $(STAMP)
	$(VENV)/bin/ruff check analyzer tests bench setup.py
	$(VENV)/bin/mypy

bench: $(NATIVE)
	$(WPY) bench/parse.py

clean:
	rm -rf $(VENV) $(WHEEL_VENV) build dist *.egg-info
	find analyzer \( -name '*.so' -o -name '*.pyd' -o -name '_native.json' \) -delete
