# Thin wrapper: every target installs the Debian packages it needs (idempotent), then builds with
# the CMake presets. `make demo` runs the main job on built-in data, `make test` runs all tests.
JOBS ?= $(shell nproc)
RELEASE := build/release

.PHONY: deps configure build demo test bench bench-recon check clean

deps:
	bash scripts/install-deps.sh

configure: deps
	cmake --preset release

build: configure
	cmake --build --preset release -j $(JOBS)

demo: build
	bash scripts/demo.sh $(RELEASE)/bin/binfuse out/demo

test: build
	ctest --preset release -j $(JOBS)

bench: configure
	bash scripts/install-deps.sh --bench
	cmake --build --preset release -j $(JOBS) --target binfuse benchmarks
	bash scripts/bench.sh $(RELEASE)

# Sanitizers (ASan + UBSan) over the unit tests.
check: deps
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

clean:
	rm -rf build out
