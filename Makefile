# The README's two commands and their helpers. Each target installs what it needs:
# Debian packages (apt-get, only those missing), a virtual environment in .venv, and the
# package itself (editable, built incrementally in build/dev). Re-running is quick.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
BUILD_DIR := build/dev
DEMO_DIR ?= out/demo
DEMO_ARGS ?=            # e.g. DEMO_ARGS=--quick: the stimulus's first 2 s only
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

# Debian 12 and 13 share these names.
APT_PACKAGES := g++ make pkg-config python3-dev python3-venv \
  libpcl-dev liboctomap-dev libeigen3-dev libfftw3-dev libgtest-dev libembree-dev \
  gcc-avr avr-libc binutils-avr simavr libsimavr-dev
# What the build and the tests need, the optional extras (trimesh, rerun-sdk) included.
PIP_PACKAGES := numpy matplotlib scipy pytest hypothesis scikit-build-core pybind11 cmake ninja trimesh rerun-sdk 'dask[distributed]'

# The package's Python files too: the editable install maps the files it saw when it was
# made, so a new module is found only after a reinstall.
SOURCES := $(shell find cpp bindings firmware cmake tests/cpp tests/firmware -type f 2>/dev/null) \
  $(shell find python -name '*.py' 2>/dev/null) CMakeLists.txt tests/CMakeLists.txt pyproject.toml
INSTALL_STAMP := $(BUILD_DIR)/.installed

.PHONY: deps venv build test test-cpp test-python demo reproduce bench ci clean
.DEFAULT_GOAL := test

deps:
	@missing=$$(for p in $(APT_PACKAGES); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "apt-get install:" $$missing; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

$(VENV)/.stamp: Makefile | deps
	@[ -x $(PY) ] || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q $(PIP_PACKAGES)
	@# opbasm (the reference PicoBlaze assembler) needs lib2to3, gone in Python 3.13.
	@if $(PY) -c 'import sys; sys.exit(sys.version_info >= (3, 13))'; then \
	  sh firmware/picoblaze/tools/install_opbasm.sh $(PY); \
	else echo "Python >= 3.13: no opbasm, the test firmware.opbasm_matches is left out"; fi
	@touch $@

venv: deps $(VENV)/.stamp

$(INSTALL_STAMP): $(VENV)/.stamp $(SOURCES)
	$(PY) -m pip install -q --no-build-isolation -e . \
	  -Cbuild-dir=$(BUILD_DIR) \
	  -Ccmake.define.PRETOUCH_BUILD_TESTS=ON -Ccmake.define.PRETOUCH_BUILD_FIRMWARE=ON \
	  -Ccmake.build-type=Release -Cbuild.verbose=false
	@touch $@

build: venv $(INSTALL_STAMP)

test-cpp: build
	$(VENV)/bin/ctest --test-dir $(BUILD_DIR) --output-on-failure -j2

test-python: build
	$(PY) -m pytest -q

test: test-cpp test-python

demo: build
	$(PY) -m pretouch demo --output $(DEMO_DIR) $(DEMO_ARGS)

# Chapter 3 in full; chapters 4-6 with small trial counts (a few minutes each). The full
# experiments: README, "Thesis chapters 4-6".
reproduce: build
	$(PY) -m pretouch reproduce ch3 --output out/ch3
	$(PY) -m pretouch reproduce ch4 --trials 10 --output out/ch4-small
	$(PY) -m pretouch reproduce ch4-reactive --quick --trials 1 --output out/ch4-reactive-quick
	$(PY) -m pretouch reproduce ch5 --trials 5 --output out/ch5-small
	$(PY) -m pretouch reproduce ch5-figures --seed 0 --output out/ch5-figures
	$(PY) -m pretouch reproduce ch6 --trials 2 --output out/ch6-quick

bench: build
	$(PY) benchmarks/bench_dsp.py
	$(PY) benchmarks/bench_camera.py
	$(PY) benchmarks/bench_table31.py
	$(PY) benchmarks/bench_planner.py
	$(PY) benchmarks/bench_segment.py
	$(PY) benchmarks/bench_map.py
	$(PY) benchmarks/bench_trial.py
	$(PY) benchmarks/bench_trials.py
	$(PY) benchmarks/bench_probe.py
	$(PY) benchmarks/bench_haptics.py

# The README's two commands on a fresh clone of the committed HEAD (see .ci/run).
ci:
	.ci/run

clean:
	rm -rf build out

# --- Reliability: fuzzing and sanitizers (README "Fuzzing and sanitizers") ---------------
.PHONY: fuzz sanitize sanitize-cpp sanitize-python
FUZZ_EXAMPLES ?= 2000
SANITIZE_DIR := build/sanitize
# EIGEN_MALLOC_ALREADY_ALIGNED=1: under ASan, Eigen would switch to its own aligned malloc
# (Memory.h tests __SANITIZE_ADDRESS__), while Debian's PCL, built without ASan, frees with
# plain free: PCL's inline Eigen code resolved to ours then frees what it did not allocate.
SANITIZE_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g \
  -DEIGEN_MALLOC_ALREADY_ALIGNED=1
# The ASan runtime must be the first library of the (uninstrumented) Python process.
# libstdc++ too: the ASan runtime must find __cxa_throw at start-up (python does not load it).
ASAN_RUNTIME = $(shell gcc -print-file-name=libasan.so) $(shell gcc -print-file-name=libstdc++.so)
SANITIZE_ENV = ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

# The fuzz targets of tests/fuzz with a large budget and random seeds (make test runs them
# small and derandomized, through tests/python/test_reliability_fuzz.py).
fuzz: build
	@$(PY) -c 'import hypothesis' 2>/dev/null || $(PY) -m pip install -q hypothesis
	cd tests/fuzz && PRETOUCH_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) PRETOUCH_FUZZ_RANDOM=1 \
	  $(abspath $(PY)) -m pytest -q -p no:cacheprovider test_fuzz.py

# ASan + UBSan: the core, the tests and the Python module built in build/sanitize (not the
# editable install), then ctest there and pytest against that module.
sanitize: sanitize-cpp sanitize-python

sanitize-cpp: venv
	$(VENV)/bin/cmake -S . -B $(SANITIZE_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_C_FLAGS="$(SANITIZE_FLAGS)" -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" \
	  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
	  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
	  -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV)/bin/ninja) \
	  -DPython_EXECUTABLE=$(abspath $(PY)) -Dpybind11_DIR=$$($(PY) -m pybind11 --cmakedir) \
	  -DPRETOUCH_BUILD_TESTS=ON -DPRETOUCH_BUILD_FIRMWARE=ON
	$(VENV)/bin/cmake --build $(SANITIZE_DIR) -j2
	$(SANITIZE_ENV) $(VENV)/bin/ctest --test-dir $(SANITIZE_DIR) --output-on-failure -j2

# The package's Python files beside the sanitized module, in build/sanitize/py; a
# sitecustomize there takes the editable install's finder out so that `import pretouch`
# finds this copy.
sanitize-python: sanitize-cpp
	@$(PY) -c 'import hypothesis' 2>/dev/null || $(PY) -m pip install -q hypothesis
	rm -rf $(SANITIZE_DIR)/py && mkdir -p $(SANITIZE_DIR)/py/pretouch
	for f in $(abspath python/pretouch)/*; do ln -s $$f $(SANITIZE_DIR)/py/pretouch/; done
	ln -s $(abspath $(SANITIZE_DIR))/bindings/_core*.so $(SANITIZE_DIR)/py/pretouch/
	cp tests/sanitize_sitecustomize.py $(SANITIZE_DIR)/py/sitecustomize.py
	PYTHONPATH=$(abspath $(SANITIZE_DIR))/py LD_PRELOAD="$(ASAN_RUNTIME)" $(SANITIZE_ENV) \
	  PRETOUCH_EXPECT_CORE=$(abspath $(SANITIZE_DIR))/bindings $(PY) -m pytest -q -p no:cacheprovider
