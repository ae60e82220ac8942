# Every target bootstraps .venv on first use: on a fresh clone the one command is all the set-up.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: test bench bench-record plan figures golden screenshot screenshot-record clean corpus-oracle goal-oracle

DEFAULT_SCENARIO := scenarios/zigzag_30.toml

# Python's bytecode cache on: with PYTHONDONTWRITEBYTECODE set (some shells and CI images set it), every
# `climb` child process of the tests and benchmarks compiled climb's modules again, about 0.4 s each.
unexport PYTHONDONTWRITEBYTECODE

$(STAMP): pyproject.toml requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet -c requirements.lock -e '.[dev]'
	touch $(STAMP)

# The suite on two pytest-xdist workers (the machines have 2 cores; TEST_WORKERS=0 runs it in one process).
# --dist loadfile keeps each test file on one worker, so its module fixtures and the per-process caches
# (tests/planning.py's solved plans, the solver cache of planner.nlp.transcription) are built once per worker.
TEST_WORKERS ?= 2

test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile

# `make bench` writes out/bench/REPORT.md; `make bench-record` also replaces the committed record bench/REPORT.md,
# only after a bench that ran every module (make stops at a failed one) and atomically (copy, then rename).
BENCH_REPORT := out/bench/REPORT.md

bench: $(STAMP)
	$(BIN)/python -m bench --report $(BENCH_REPORT)

bench-record: bench
	cp $(BENCH_REPORT) bench/REPORT.md.tmp && mv bench/REPORT.md.tmp bench/REPORT.md

plan: $(STAMP)
	mkdir -p out
	$(BIN)/climb plan $(DEFAULT_SCENARIO) -o out/zigzag_30.plan.json --rrd out/zigzag_30.rrd --figure out/zigzag_30.png

golden: $(STAMP)
	$(BIN)/python -m planner.golden --update

# the multi-start oracle of the random corpus (about 20 min): tests/corpus_oracle.json, read by `make bench`
corpus-oracle: $(STAMP)
	$(BIN)/python -m bench.bench_corpus --oracle

# the exhaustive enumeration of the goal search's small cases (about 15 minutes): tests/goal_oracle.json, read by
# tests/strategy/test_goal_search.py; written once every case finished (`make goal-oracle CASES=goal_rough7` for one)
goal-oracle: $(STAMP)
	$(BIN)/python -m tests.goal_enumeration --update $(CASES)

# `make screenshot` renders the default plan's views into out/screenshots/ (untracked); `make screenshot-record`
# also replaces the README's pictures in docs/, only after every capture passed the script's check.
SHOTS := knot0 liftoff last
screenshot: plan
	mkdir -p out/screenshots
	$(BIN)/python -m viz.screenshot out/zigzag_30.rrd --shot 0 out/screenshots/rerun_knot0.png \
		--shot liftoff out/screenshots/rerun_liftoff.png --shot last out/screenshots/rerun_last.png

screenshot-record: screenshot
	for shot in $(SHOTS); do cp out/screenshots/rerun_$$shot.png docs/rerun_$$shot.png.tmp && \
		mv docs/rerun_$$shot.png.tmp docs/rerun_$$shot.png || exit 1; done

figures: $(STAMP)
	$(BIN)/climb figures -o figures

clean:
	rm -rf $(VENV) .pytest_cache *.egg-info
