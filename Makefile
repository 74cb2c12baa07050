# The two setup commands. Each installs the Debian packages it needs, then builds.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: demo figures test test-sanitize build build-sanitize deps clean

deps:
	bash scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	bash scripts/demo.sh $(BUILD) out

# The paper's figures (docs/FIGURES.md) from the meshes in ../shared/data into docs/figures/.
figures: build
	bash scripts/figures.sh $(BUILD) docs/figures ../shared/data

# The whole suite, then (SANITIZE=1, the default) the loaders, the graph and the tools again
# under ASan + UBSan (see test-sanitize); SANITIZE=0 skips the second part.
SANITIZE ?= 1
SANITIZE_BUILD ?= build-sanitize
SANITIZE_SUBSET ?= -R '$(shell cat tests/sanitize_subset.txt 2>/dev/null)'
test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
ifeq ($(SANITIZE),1)
	$(MAKE) test-sanitize SANITIZE_TESTS="$(SANITIZE_SUBSET)"
endif

# Everything built with -fsanitize=address,undefined (AR_SANITIZE): a report aborts the
# process and fails its test; leaks only suppressed inside the loader and Mesa (cmake/lsan.supp).
# SANITIZE_TESTS="" runs the whole suite; make test passes the CI subset.
SANITIZE_TESTS ?=
# The tests' executables and the tools they run (no benchmarks, no shared library: the
# package tests stay in the normal build).
build-sanitize: deps
	cmake -S . -B $(SANITIZE_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAR_SANITIZE=ON \
	  -DAR_BUILD_BENCHMARKS=OFF -DAR_BUILD_SHARED=OFF
	cmake --build $(SANITIZE_BUILD) -j $(JOBS)

SANITIZER_ENV = ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:exitcode=86 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=86 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/cmake/lsan.supp:print_suppressions=0
test-sanitize: build-sanitize
	cd $(SANITIZE_BUILD) && $(SANITIZER_ENV) ctest --output-on-failure -j $(JOBS) $(SANITIZE_TESTS)

clean:
	rm -rf $(BUILD) $(SANITIZE_BUILD) out
