# The README's commands. Everything is installed from environment.lock into .venv.
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
NOTEBOOK_TIMEOUT ?= 600
# CI only (.ci/run): nbmake executes copies of the notebooks in $(EXECUTED) and the book
# renders those that are still current (.ci/executed.py). Empty: every notebook is
# executed by both commands, each from a fresh kernel.
EXECUTED ?=
BOOK_FLAGS := --all -W -n --keep-going
# pytest-xdist workers: unit tests and doctests on every core, notebooks two at a time
# (each notebook's kernel is one more process; 2 suits a 2-core machine).
JOBS    ?= auto
NB_JOBS ?= 2
# make rerun NB=05_case_two_dof PARAMS="-p QUBITS 6": papermill's own options
NB      ?=
PARAMS  ?=

.PHONY: book test lock clean rerun check-book

$(STAMP): environment.lock pyproject.toml
	@command -v $(PYTHON) >/dev/null || { echo "error: $(PYTHON) not found (Python 3.11 is required; set PYTHON=...)"; exit 1; }
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes --no-deps -r environment.lock
	# qkinlib itself, editable, with no dependency resolution so the pins stay untouched
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	$(BIN)/python -m pip check
	touch $(STAMP)

book: $(STAMP)
	rm -rf _build  # no stale doctrees: every page is read and every notebook executed anew
ifeq ($(strip $(EXECUTED)),)
	$(BIN)/jupyter-book build . --toc book/_toc.yml --config _config.yml $(BOOK_FLAGS)
	$(BIN)/python benchmarks/build_times.py --book _build
else
	$(BIN)/python .ci/executed.py stage $(EXECUTED) _build/stage
	$(BIN)/jupyter-book build _build/stage --path-output . --toc $(CURDIR)/_build/stage/book/_toc.yml \
	    --config $(CURDIR)/_build/stage/_config.yml $(BOOK_FLAGS)
	$(BIN)/python benchmarks/build_times.py --book _build --nbmake $(EXECUTED)/nbmake.xml
endif
	@echo "Book built: file://$(CURDIR)/_build/html/index.html"

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m pytest -n $(JOBS) --dist loadfile --doctest-modules qkinlib tests
ifeq ($(strip $(EXECUTED)),)
	$(BIN)/python -m pytest -n $(NB_JOBS) --nbmake --nbmake-timeout=$(NOTEBOOK_TIMEOUT) \
	    --durations=0 notebooks
else
	$(BIN)/python .ci/executed.py prepare $(EXECUTED)
	$(BIN)/python -m pytest -n $(NB_JOBS) --nbmake --nbmake-timeout=$(NOTEBOOK_TIMEOUT) --overwrite \
	    -p no:cacheprovider --junitxml=$(EXECUTED)/nbmake.xml $(EXECUTED)/notebooks \
	    || { $(BIN)/python benchmarks/build_times.py --nbmake $(EXECUTED)/nbmake.xml; exit 1; }
	$(BIN)/python .ci/executed.py record $(EXECUTED)
	$(BIN)/python benchmarks/build_times.py --nbmake $(EXECUTED)/nbmake.xml \
	    --cells $(EXECUTED)/notebooks
endif

# One chapter again with other parameters (papermill; the chapter's cell tagged
# `parameters`): the executed copy is written to _build/rerun/$(NB).ipynb.
rerun: $(STAMP)
	$(BIN)/python tools/rerun.py $(NB) $(PARAMS)

# The built book in headless Chromium, offline (tools/check_book.py); skips with a
# message when no Chromium is found (/usr/bin/chromium or $$CHROMIUM).
check-book: $(STAMP)
	$(BIN)/python tools/check_book.py _build/html --known .ci/check_book_known.txt

# Regenerate the pinned, hashed lock from the ranges in pyproject.toml (needs the registry).
lock: $(STAMP)
	$(BIN)/uv pip compile pyproject.toml --extra dev --generate-hashes \
	    --python-version 3.11 --python-platform x86_64-manylinux_2_36 \
	    --no-header --annotation-style line -o environment.lock

clean:
	rm -rf _build _executed .venv
