# liggghts-fluids: fluids for LIGGGHTS. `make demo`, `make test` (= `make test-unit` +
# `make test-scripts`), `make bench`.
# Each target installs what is missing (Debian packages, Python packages), configures
# and builds incrementally.

BUILD     ?= build
JOBS      ?= $(shell nproc)
PYTHON    ?= python3
SUDO      := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
DEB_PKGS  := liggghts libliggghts-dev openmpi-bin libopenmpi-dev libeigen3-dev \
             googletest libgtest-dev liggghts-doc cmake g++ make
STAMP     := $(BUILD)/.deps-installed

.PHONY: all setup build demo test test-unit test-scripts validate bench report clean

all: build

# Debian packages and Python packages, once per build folder.
$(STAMP): requirements.txt
	@missing=""; for p in $(DEB_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then echo "Installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $$missing; fi
	@$(PYTHON) -c "import numpy, pytest, matplotlib, xdist" 2>/dev/null || $(PYTHON) -m pip install -q -r requirements.txt
	@mkdir -p $(BUILD) && touch $@

setup: $(STAMP)

build: $(STAMP)
	@[ -f $(BUILD)/CMakeCache.txt ] || cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

# The default scene: single-particle sedimentation, two-way coupling, Stokes drag.
demo: build
	$(PYTHON) validation/run.py sps --coupling two-way --drag stokes --resolution 3 --hc 5 --demo

# The script tests run on every core (pytest-xdist); tests that share one run are kept on
# one worker (--dist loadgroup, their xdist_group mark).
PYTEST_JOBS ?= -n $(JOBS) --dist loadgroup
# Every log of `make test-scripts` ends with the slowest tests, so that a test that grows
# shows in CI.
PYTEST_DURATIONS ?= --durations=30

# `make test` is both parts: the unit tests (ctest), then the script tests (pytest).
test: test-unit test-scripts

test-unit: build
	cd $(BUILD) && ctest --output-on-failure

# When the unit tests are asked for too (`make test`), the script tests wait for them,
# under `make -j` as well; on their own they need only the build.
test-scripts: build $(if $(filter test test-unit,$(MAKECMDGOALS)),test-unit)
	$(PYTHON) -m pytest -q $(PYTEST_JOBS) $(PYTEST_DURATIONS) validation

# Long validation runs (resolution sweep, all couplings): see docs/validation.md, which says
# what each piece checks and how long it takes. Every command exits non-zero when its claims
# fail, and make stops there.
validate: build
	@$(PYTHON) -c "import lbmpy" 2>/dev/null || $(PYTHON) -m pip install -q -r requirements-bench.txt
	$(PYTHON) -m pytest -q $(PYTEST_JOBS) -m validation validation
	$(PYTHON) validation/sweep_sps.py
	$(PYTHON) validation/run.py poppy-seed-sweep --workdir $(BUILD)/validate/poppy-seed-sweep
	$(PYTHON) validation/run.py cpb-slab
	$(PYTHON) validation/run.py lb-sedimentation --full --ranks $(JOBS)
	$(PYTHON) validation/run.py sc-laplace --full --ranks $(JOBS)
	$(PYTHON) validation/run.py sc-contact-angle --full --ranks $(JOBS)
	$(PYTHON) validation/run.py sc-crosscheck

# Speed against error: the quick cases (LONG=1: the long ones too) into report/report.md
# (error against wall time per method and resolution, stamped with machine, date, commit).
report: build
	$(PYTHON) validation/report.py --out report $(if $(LONG),--long)

bench: build
	@$(PYTHON) -c "import lbmpy" 2>/dev/null || $(PYTHON) -m pip install -q -r requirements-bench.txt
	$(PYTHON) validation/bench.py

clean:
	rm -rf $(BUILD)
