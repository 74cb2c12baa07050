# The two setup commands. Each installs the Debian packages it needs, then builds.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: demo figures test test-sanitize test-sanitize-loaders build build-sanitize deps clean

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

# The whole suite, then (SANITIZE=1, the default) every loader again under ASan + UBSan: the
# loader mutation and regression tests built from the loader sources alone
# (tests/fuzz/CMakeLists.txt, build-sanitize-loaders/). SANITIZE=0 skips that part;
# `make test-sanitize` runs the whole suite, graph and tools included, under the sanitizers.
SANITIZE ?= 1
SANITIZE_BUILD ?= build-sanitize
SANITIZE_FLAGS = -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
ifeq ($(SANITIZE),1)
	$(MAKE) test-sanitize-loaders
endif

test-sanitize-loaders: deps
	cmake -S tests/fuzz -B build-sanitize-loaders -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAR_FUZZ_MODE=none \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined"
	cmake --build build-sanitize-loaders -j $(JOBS) --target ar_loader_tests
	$(SANITIZER_ENV) build-sanitize-loaders/ar_loader_tests

# Everything built with -fsanitize=address,undefined (AR_SANITIZE): a report aborts the
# process and fails its test; leaks only suppressed inside the loader and Mesa (cmake/lsan.supp).
# SANITIZE_TESTS="-R regex" runs a part of it.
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
	rm -rf $(BUILD) $(SANITIZE_BUILD) build-sanitize-loaders out
