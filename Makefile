# vibiso: thin wrapper around CMake. `make demo`, `make test`, `make bench`, `make pipelines`,
# `make fuzz`, `make clean`.
# SANITIZE=1 builds into build-asan with AddressSanitizer + UndefinedBehaviorSanitizer.
JOBS ?= $(shell nproc 2>/dev/null || echo 2)

ifeq ($(SANITIZE),1)
BUILD_DIR ?= build-asan
# -O1 with line tables: full sanitizer coverage and readable stack traces, at about half the
# compile time of -O2 -g on the Eigen-heavy sources (the test sources compile at -O0 here: see
# cmake/BuildSpeed.cmake). The by-hand tools no test runs are left out of this build (they are
# built in the other).
CMAKE_FLAGS += -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVIBISO_SANITIZE=ON \
               "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DVIBISO_BUILD_TOOLS=OFF
else
BUILD_DIR ?= build
CMAKE_FLAGS += -DCMAKE_BUILD_TYPE=Release
endif
CMAKE_FLAGS += -DVIBISO_ASSERTIONS=ON

VIBISO := $(BUILD_DIR)/apps/vibiso/vibiso

.PHONY: all deps configure build test demo pipelines bench fuzz clean

all: build

deps:
	@scripts/install-deps.sh

# A new build tree uses Ninja when it is installed (scripts/install-deps.sh installs it): Ninja
# compiles a target's sources without waiting for the libraries it links to be built, which
# keeps both cores busy through the unity build's long units (docs/build.md).
# It compiles with clang++ when that is installed (scripts/install-deps.sh installs it) and no
# compiler was named: clang++ 14 compiles vibiso in about 60 % of g++ 12's time, and the code it
# makes runs within 5 % of g++'s either way (docs/build.md). `make CXX=g++` (or CXX in the
# environment) names a compiler; both are supported. The choice is made in the recipe, after
# `deps` has installed the packages. A tree configured before keeps its generator and compiler.
ifneq ($(filter environment command line,$(origin CXX)),)
VIBISO_CXX := $(CXX)
endif

configure: deps
	@if [ ! -f $(BUILD_DIR)/CMakeCache.txt ]; then \
	  gen=; command -v ninja >/dev/null && gen="-G Ninja"; \
	  cxx="$(VIBISO_CXX)"; cc=; \
	  if [ -z "$$cxx" ] && command -v clang++ >/dev/null && command -v clang >/dev/null; then \
	    cxx=clang++; cc=clang; \
	  fi; \
	  cmake -S . -B $(BUILD_DIR) $$gen $${cxx:+-DCMAKE_CXX_COMPILER=$$cxx} \
	    $${cc:+-DCMAKE_C_COMPILER=$$cc} $(CMAKE_FLAGS) >/dev/null; \
	else \
	  cmake -S . -B $(BUILD_DIR) $(CMAKE_FLAGS) >/dev/null; \
	fi

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# LeakSanitizer ignores leaks inside libhdf5 on damaged files (tests/lsan.supp says why).
export LSAN_OPTIONS := suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The default study (pipelines/uqp-fixed-tone) into reports/demo/.
demo: build
	@scripts/demo.sh $(VIBISO) reports/demo

# Every study of pipelines/ (pipelines/README.md) into reports/<study>/.
pipelines: build
	$(MAKE) -C pipelines -j $(JOBS) all VIBISO=$(CURDIR)/$(VIBISO)

bench: CMAKE_FLAGS += -DVIBISO_BUILD_BENCH=ON
bench: build
	@bench/run.sh $(BUILD_DIR)

# The fuzz harnesses (fuzz/) as libFuzzer targets of the sanitizer tree (build-asan), each run
# for FUZZ_TIME seconds on seeds from data/ and from files vibiso writes (scripts/fuzz.sh;
# docs/build.md, "Fuzzing"). FUZZ_TARGETS="table mat" picks harnesses. Fails on any crash, leak
# or timeout found; the inputs are in build-asan/fuzz/crashes/<harness>/.
FUZZ_TIME ?= 60
FUZZ_TARGETS ?=
fuzz:
	@$(MAKE) --no-print-directory build SANITIZE=1
	@FUZZ_TIME="$(FUZZ_TIME)" FUZZ_TARGETS="$(FUZZ_TARGETS)" scripts/fuzz.sh build-asan

clean:
	rm -rf build build-asan build-bench
