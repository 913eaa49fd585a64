# The two commands a new machine needs: `make demo` and `make test`. Both install what is
# missing from Debian's packages (apt-get, only when something is missing), configure and
# build with CMake, then run. Other targets: build, test-sanitize, fuzz, packing, clean.
BUILD   ?= build/release
JOBS    ?= $(shell nproc)
MDEM    := $(BUILD)/app/mdem
DEMO_DIR ?= runs/cliff_conventional

# The tests read our VTK files with VTK's Python: ParaView's (python3-paraview, with pvpython)
# where ParaView is installed, else Debian's python3-vtk9. The two packages conflict, and
# installing python3-vtk9 would remove ParaView's: it is asked for only without ParaView.
VTK_PYTHON := $(shell dpkg-query -W -f='$${Status}' python3-paraview 2>/dev/null | \
                grep -q "install ok installed" || echo python3-vtk9)
PACKAGES := build-essential cmake git python3 $(VTK_PYTHON) libtomlplusplus-dev libcli11-dev zlib1g-dev \
            nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev libcairo2-dev ffmpeg \
            libfftw3-dev libopenmpi-dev openmpi-bin \
            clang-format pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest \
            python3-venv python3-pip python3-setuptools python3-wheel
FUZZ_PACKAGES := clang libclang-rt-14-dev
# The study's report computes spectra and draws two charts (tools/paper_report.py).
PAPER_PACKAGES := python3-numpy python3-matplotlib

ASAN_BUILD   ?= build/asan
FUZZ_SECONDS ?= 60
# -O1 keeps the sanitized suite to a few minutes (the cliff-collapse regression test steps
# 160 000 disk-steps a run); the sanitizers see the same code.
SANITIZE_FLAGS := -O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all

.PHONY: deps deps-fuzz build demo test python format-check test-sanitize fuzz paper packing clean bench

# Installs the Debian packages of the list $(1) that are missing; apt-get runs only when one is.
# It never removes a package to make room (--no-remove): a conflict stops it, with apt's
# reason and ours, and leaves the machine as it was.
define install_missing
	@missing=""; for p in $(1); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  SUDO=""; [ "$$(id -u)" -ne 0 ] && SUDO=sudo; \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-remove $$missing || { \
	    echo "make: apt-get did not install$$missing, and removed nothing: make never removes a" \
	         "package. If apt says that one would have to go, install these yourself, choosing" \
	         "what to remove." >&2; \
	    exit 1; }; \
	fi
endef

deps:
	$(call install_missing,$(PACKAGES))

# clang and its runtime libraries (libFuzzer, sanitizers) for the fuzz targets.
deps-fuzz: deps
	$(call install_missing,$(FUZZ_PACKAGES))

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

# The paper's case a: the shared cliff packing, right wall removed at t = 0, 4 s.
demo: build
	$(MDEM) run examples/cliff_conventional.toml -o $(DEMO_DIR) --overwrite
	@echo "Open $(DEMO_DIR)/particles.pvd in ParaView; the numbers are in $(DEMO_DIR)/summary.json"

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The Python package mdem (python/, docs/api.md): installs what it needs if missing, builds the
# module into $(BUILD)/python. Use it from the repository with
#   PYTHONPATH=build/release/python /usr/bin/python3 -c 'import mdem; print(mdem.__version__)'
# or install it into a virtual environment (Debian's pip, offline):
#   python3 -m venv --system-site-packages .venv && .venv/bin/pip install --no-build-isolation .
python: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DMDEM_BUILD_PYTHON=ON
	cmake --build $(BUILD) -j $(JOBS) --target mdem_python

# Fails when a C++ file has drifted from .clang-format.
format-check:
	clang-format --dry-run --Werror $$(git ls-files '*.cpp' '*.hpp')

# The step benchmark (bench/README.md): writes bench/results/step.md; MDEM_BENCH_LARGE=1 adds 1e6.
bench: build
	bench/run.sh $(BUILD)

# The whole suite again, built with g++'s AddressSanitizer (leaks included) and
# UndefinedBehaviorSanitizer: any report aborts the test that caused it, so it fails. One
# leak report is suppressed: the font pattern that cairo_select_font_face caches for the
# process in fontconfig, freed only by cairo_debug_reset_static_data() and FcFini().
test-sanitize: deps
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" \
	  -DMDEM_BUILD_BENCH=OFF
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	printf 'leak:libfontconfig.so\n' > $(ASAN_BUILD)/lsan.supp
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(abspath $(ASAN_BUILD))/lsan.supp:print_suppressions=0 \
	  ctest --output-on-failure -j $(JOBS)

# libFuzzer on the scenario and assembly CSV readers, FUZZ_SECONDS per target (clang, in
# build-fuzz); a crash fails and is kept in fuzz/crashes/, replayed by the unit tests.
fuzz: deps-fuzz
	bash fuzz/run.sh $(FUZZ_SECONDS)

# The paper's whole study: packing, the five cases, parameter studies, figures, animations
# and docs/paper-results.md (tools/paper.sh; five minutes on two cores).
paper: build
	$(call install_missing,$(PAPER_PACKAGES))
	bash tools/paper.sh $(MDEM)

# Regenerates the shared packing that every cliff example loads.
packing: build
	$(MDEM) pack examples/cliff_packing.toml -o examples/cliff_packing.csv --overwrite

clean:
	rm -rf build
