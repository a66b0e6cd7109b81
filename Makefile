# The README's two commands and their helpers. Each target installs what it needs:
# Debian packages (apt-get, only those missing), a virtual environment in .venv, and the
# package itself (editable, built incrementally in build/dev). Re-running is quick.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
BUILD_DIR := build/dev
DEMO_DIR ?= out/demo
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

# Debian 12 and 13 share these names.
APT_PACKAGES := g++ make pkg-config python3-dev python3-venv \
  libpcl-dev liboctomap-dev libeigen3-dev libfftw3-dev libgtest-dev libembree-dev \
  gcc-avr avr-libc binutils-avr simavr libsimavr-dev
PIP_PACKAGES := numpy matplotlib scipy pytest scikit-build-core pybind11 cmake ninja trimesh rerun-sdk

SOURCES := $(shell find cpp bindings firmware cmake tests/cpp tests/firmware -type f 2>/dev/null) \
  CMakeLists.txt tests/CMakeLists.txt pyproject.toml
INSTALL_STAMP := $(BUILD_DIR)/.installed

.PHONY: deps venv build test test-cpp test-python demo reproduce bench clean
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
	else echo "Python >= 3.13: no opbasm, the test firmware.opbasm_matches is skipped"; fi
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
	$(PY) -m pretouch demo --output $(DEMO_DIR)

reproduce: build
	$(PY) -m pretouch reproduce ch3 --output out/ch3

bench: build
	$(PY) benchmarks/bench_dsp.py
	$(PY) benchmarks/bench_camera.py
	$(PY) benchmarks/bench_table31.py
	$(PY) benchmarks/bench_map.py

clean:
	rm -rf build out
