# Every target sets itself up on first use: .venv, torch (CPU build) first, the project, the pose models.
VENV   := .venv
PY     := $(VENV)/bin/python
CLI    := $(VENV)/bin/pose2drone
STAMP  := $(VENV)/.installed
DATA   ?= ../shared/data
# make fuzz: how long each atheris harness under fuzz/ runs.
FUZZ_SECONDS ?= 1800

.PHONY: setup models browser demo perceive test bench soak fuzz

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# The pinned CPU build first, so the project's torch range is already met.
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[dev]'
	# djitellopy is only the reference client of a cross-check; its own deps would add a second OpenCV.
	$(PY) -m pip install -q --no-deps djitellopy==2.5.0
	touch $@

setup: $(STAMP)

models: $(STAMP)
	$(CLI) models fetch

demo: models
	$(CLI) demo --out out/demo

perceive: models
	$(CLI) perceive $(DATA)/gestures

# The HUD's browser test drives Debian's headless Chromium.
browser:
	command -v chromium >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; }

test: models browser
	$(PY) -m pytest

# Every benchmark but the half-hour soak, which has its own target.
bench: models
	for script in $(filter-out bench/soak.py,$(wildcard bench/*.py)); do $(PY) $$script || exit 1; done

soak: models
	$(PY) bench/soak.py

# Each harness in turn, coverage-guided; its corpus grows run to run, crashes land in fuzz/crashes/.
fuzz: $(STAMP)
	$(PY) -c 'import atheris' 2>/dev/null || $(PY) -m pip install -q -e '.[fuzz]'
	mkdir -p fuzz/crashes
	status=0; for harness in $(filter-out fuzz/file_input.py,$(wildcard fuzz/*.py)); do \
		name=$$(basename $$harness .py); mkdir -p fuzz/corpus/$$name; \
		$(PY) $$harness fuzz/corpus/$$name -max_total_time=$(FUZZ_SECONDS) \
			-artifact_prefix=fuzz/crashes/$$name- || status=1; \
	done; exit $$status
