# Every target bootstraps .venv on first use: on a fresh clone the one command is all the set-up.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: test bench plan figures clean

$(STAMP): pyproject.toml requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -c requirements.lock -e '.[dev]'
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python -m bench --report bench/REPORT.md

figures: $(STAMP)
	$(BIN)/climb figures -o figures

clean:
	rm -rf $(VENV) .pytest_cache *.egg-info
