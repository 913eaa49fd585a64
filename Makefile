# The two commands a new machine needs: `make demo` and `make test`. Both install what is
# missing from Debian's packages (apt-get, only when something is missing), configure and
# build with CMake, then run. Other targets: build, packing, clean.
BUILD   ?= build/release
JOBS    ?= $(shell nproc)
MDEM    := $(BUILD)/app/mdem
DEMO_DIR ?= runs/cliff_conventional

PACKAGES := build-essential cmake git python3 python3-vtk9 libtomlplusplus-dev libcli11-dev \
            nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev libcairo2-dev

.PHONY: deps build demo test packing clean

deps:
	@missing=""; for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  SUDO=""; [ "$$(id -u)" -ne 0 ] && SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

# The paper's case a: the shared cliff packing, right wall removed at t = 0, 4 s.
demo: build
	$(MDEM) run examples/cliff_conventional.toml -o $(DEMO_DIR) --overwrite
	@echo "Open $(DEMO_DIR)/particles.pvd in ParaView; the numbers are in $(DEMO_DIR)/summary.json"

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# Regenerates the shared packing that every cliff example loads.
packing: build
	$(MDEM) pack examples/cliff_packing.toml -o examples/cliff_packing.csv --overwrite

clean:
	rm -rf build
