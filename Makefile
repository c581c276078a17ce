# Two commands do everything on a fresh machine: `make run` and `make test`.
# Both are idempotent: the venv, the install and TeX Live are set up once.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.crosswind-installed
OUT    ?= out
TEX_PACKAGES := texlive-latex-base texlive-latex-recommended texlive-latex-extra \
                texlive-fonts-recommended latexmk poppler-utils

.PHONY: run test docs setup tex cmake bench bench-quick lint clean

# the main job: CWCs of the embedded baseline over all 77 points, figures and the PDF report
run: setup
	$(VENV)/bin/crosswind cwc --out $(OUT)/cwc-baseline

# two pytest workers: most tests are one process, so the suite's wall time on 2 cores nearly halves
test: setup
	$(PY) -m pytest -n 2 --dist loadfile

setup: $(STAMP) tex cmake

# the documentation site: docs/_build/html, warnings as errors, every notebook page executed (a failing cell fails
# the build); the crosswind of .venv is first on PATH so that the pages' commands run this checkout
DOCS_STAMP := $(VENV)/.crosswind-docs-installed
$(DOCS_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -e ".[dev,docs]"
	@touch $(DOCS_STAMP)

docs: setup $(DOCS_STAMP)
	rm -rf docs/_build/html docs/_build/doctrees
	PATH="$(abspath $(VENV))/bin:$$PATH" $(PY) -m sphinx -W --keep-going -b html $(SPHINXOPTS) docs docs/_build/html
	$(PY) docs/_tools/check_site.py docs/_build/html

$(PY):
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(PY) setup.cfg pyproject.toml
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev]"
	@touch $(STAMP)

# TeX Live subset for the PDF reports (and poppler-utils for the report tests).
tex:
	@if command -v pdflatex >/dev/null 2>&1 && command -v pdftotext >/dev/null 2>&1; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	  echo "Installing TeX Live subset with apt-get (once)..."; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $(TEX_PACKAGES) >/dev/null; \
	else \
	  echo "pdflatex not found: reports will be written as .tex only. To get PDFs run:"; \
	  echo "  sudo apt-get install $(TEX_PACKAGES)"; \
	fi

# cmake for the exported C package's CMake build test (crosswind export c); make is already here.
cmake:
	@if command -v cmake >/dev/null 2>&1; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	  echo "Installing cmake with apt-get (once)..."; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends cmake >/dev/null; \
	else \
	  echo "cmake not found: the CMake leg of the C-export test is skipped. To run it: sudo apt-get install cmake"; \
	fi

bench: setup
	$(PY) benchmarks/b1_simulation.py
	$(PY) benchmarks/b2_cwc_table.py
	$(PY) benchmarks/b3_calibration.py
	$(PY) benchmarks/b4_export.py
	$(PY) benchmarks/b5_line_risk.py
	$(PY) benchmarks/b6_gradient.py
	$(PY) benchmarks/b7_batch.py
	$(PY) benchmarks/b8_reference_check.py
	$(PY) benchmarks/b9_probabilistic_cwc.py --dask --split
	$(PY) benchmarks/b10_fragility_risk.py
	$(PY) benchmarks/b11_adversary.py
	$(PY) benchmarks/b12_fmu.py
	$(PY) benchmarks/b13_contact.py

# every benchmark's quick mode (tiny grids and budgets, the same code path): what the suite runs
bench-quick: setup
	for b in benchmarks/b*_*.py; do $(PY) $$b --quick || exit 1; done

lint: setup
	$(VENV)/bin/ruff check .

clean:
	rm -rf $(OUT) .pytest_cache build dist *.egg-info
