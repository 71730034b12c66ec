# Thin wrapper: every target installs the Debian packages it needs (idempotent), then builds with
# the CMake presets. `make demo` runs the main job on built-in data, `make test` runs all tests.
JOBS ?= $(shell nproc)
RELEASE := build/release

.PHONY: deps configure build demo test sanitize bench bench-recon check fuzz clean

deps:
	bash scripts/install-deps.sh
	bash scripts/install-web-deps.sh

configure: deps
	cmake --preset release

build: configure
	cmake --build --preset release -j $(JOBS)

demo: build
	bash scripts/demo.sh $(RELEASE)/bin/binfuse out/demo

# All tests (unit, integration, realdata) on the release build, then the unit tests again under
# AddressSanitizer + UndefinedBehaviorSanitizer (the asan build compiles only the unit tests and
# what they link: target unit_tests).
test: build
	ctest --preset release -j $(JOBS)
	$(MAKE) --no-print-directory sanitize

sanitize:
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS) --target unit_tests
	ctest --preset asan -j $(JOBS)

bench: configure
	bash scripts/install-deps.sh --bench
	cmake --build --preset release -j $(JOBS) --target binfuse benchmarks
	bash scripts/bench.sh $(RELEASE)
	$(RELEASE)/bin/binfuse report docs --out out/bench/report.html

# The paper's comparisons on the simulated data set: Table 1 and Fig. 8 (bench-recon), then
# Table 2 (bench-detect on the same scenes and fused meshes), merged into docs/results.md.
# BENCH_PRESET=paper (default: the paper's scale, writes docs/) or quick (0.25 scale, a smoke run:
# writes out/bench-recon-quick/docs, never docs/). A killed run resumes where it stopped.
BENCH_PRESET ?= paper
BENCH_WORK := $(if $(filter quick,$(BENCH_PRESET)),out/bench-recon-quick,out/bench-recon)
BENCH_DOCS := $(if $(filter quick,$(BENCH_PRESET)),$(BENCH_WORK)/docs,docs)
bench-recon: build
	$(RELEASE)/bin/binfuse bench-recon --preset $(BENCH_PRESET) --work $(BENCH_WORK) --out $(BENCH_DOCS) --jobs 1
	$(RELEASE)/bin/binfuse bench-detect --data $(BENCH_WORK)/data --fused $(BENCH_WORK)/fused \
	    --out-json $(BENCH_WORK)/detect/table2.json --poses-dir $(BENCH_WORK)/detect/poses
	$(RELEASE)/bin/binfuse bench-recon --preset $(BENCH_PRESET) --work $(BENCH_WORK) --out $(BENCH_DOCS) --phase report
	$(RELEASE)/bin/binfuse report $(BENCH_WORK) --out $(BENCH_WORK)/report.html

# Coverage-guided fuzzing of every reader (fuzz/, docs/reliability.md): libFuzzer + ASan + UBSan
# (clang 14, preset fuzz), FUZZ_RUNS executions (default 1 million) or FUZZ_SECONDS (default 600)
# per harness, whichever comes first; summary in out/fuzz/summary.md. `make test` replays the seed
# corpora (FuzzReplay.*).
fuzz:
	bash scripts/install-deps.sh --fuzz
	bash scripts/fuzz.sh

# Only the sanitizer job (ASan + UBSan over the unit tests).
check: deps
	$(MAKE) --no-print-directory sanitize

clean:
	rm -rf build out
