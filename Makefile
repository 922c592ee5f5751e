# vpflip: `make demo` runs the main job, `make test` runs every test.
# Both install what is missing first: Debian packages, a .venv, the package.
SHELL := /bin/bash
.DEFAULT_GOAL := help

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
# ffmpeg: the MP4 animations (vpflip reproduce --animate, the gallery) and their test, which
# skipped without it.
APT_PACKAGES := libeigen3-dev libsundials-dev libgtest-dev libbenchmark-dev ffmpeg
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
BUILD := build
CPP_BUILD := $(BUILD)/cpp
INSTALL_PREFIX := $(BUILD)/install
CONSUMER_BUILD := $(BUILD)/consumer
export OPENBLAS_NUM_THREADS ?= 1
# The tracking run's figures (SciPy's solve_bvp on NumPy and OpenBLAS) move by about 1.5e-8
# relative with the SIMD kernels the two pick for the CPU: on an AVX-512 machine NumPy's X86_V4
# loops and OpenBLAS's SkylakeX kernels give other round-off than the AVX2 ones the golden file
# (tests/golden/paper_runs.json) was recorded with. Pinning the AVX2 kernels makes the golden test
# hold to 1e-9 on every x86-64-v3 machine; override both to run on an older CPU.
export NPY_DISABLE_CPU_FEATURES ?= X86_V4
export OPENBLAS_CORETYPE ?= Haswell

.PHONY: help deps venv install cpp cpp-test consumer-test py-test test demo bench bench-smoke benchmarks bench-compare clean \
        sanitize sanitize-python fuzz memcheck mutation \
        stubs docs gallery embedded embedded-deps embedded-probe

# Every target with one line each: the "## " comment after its name.
help:  ## this list
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | sed -E 's/^([a-z-]+):.*## (.*)/  make \1\t\2/' | expand -t 22

# Debian packages, installed only when one is missing.
deps:  ## install the Debian packages that are missing (apt, --no-install-recommends)
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y --no-install-recommends $$missing; \
	fi

$(VENV)/.ready: pyproject.toml requirements-dev.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q -r requirements-dev.txt
	# RotorPy's SE3Control is the independent check of Lee's controller (tests/python/test_lee_rotorpy.py);
	# it needs only numpy and scipy, so its simulator's dependencies (gymnasium, cvxopt, ...) stay out.
	$(PIP) install -q --no-deps rotorpy==3.0.0
	touch $@

venv: $(VENV)/.ready  ## the virtual environment .venv with the pinned tools (requirements-dev.txt)

# The core is compiled once: the wheel build (scikit-build-core, a persistent build folder)
# builds the libraries, the module and the C++ tests in $(CPP_BUILD); ctest and
# the consumer test use that same tree. flock serialises concurrent installs from parallel shells.
install: deps venv  ## build everything once (libraries, module, C++ tests) and install the package
	@mkdir -p $(BUILD)
	flock $(BUILD)/.install.lock $(PIP) install -q --no-build-isolation --no-deps \
	  -Cbuild-dir=$(CPP_BUILD) -Ccmake.define.VPFLIP_BUILD_TESTS=ON .

cpp: install  ## the C++ libraries and tests (built by install)

cpp-test: cpp  ## the GoogleTest suite (ctest)
	cd $(CPP_BUILD) && ctest --output-on-failure -j $(JOBS)

# Install the C++ package (component "cpp") from the same tree into a fresh prefix and build the
# separate consumer project against it with find_package(vpflip).
consumer-test: cpp  ## install the C++ package and build and run examples/cpp_consumer against it
	rm -rf $(INSTALL_PREFIX) $(CONSUMER_BUILD)
	cmake --install $(CPP_BUILD) --component cpp --prefix $(INSTALL_PREFIX)
	cmake -S examples/cpp_consumer -B $(CONSUMER_BUILD) -G Ninja \
	  -DCMAKE_PREFIX_PATH=$(abspath $(INSTALL_PREFIX))
	cmake --build $(CONSUMER_BUILD)
	@# The consumers link vpflip::control and vpflip::flight alone: no SUNDIALS library on a link
	@# line, and the flight consumer none of the exception-enabled libraries.
	@if grep -qi sundials $(CONSUMER_BUILD)/build.ninja; then \
	  echo "consumer-test: the consumer links SUNDIALS"; exit 1; fi
	@if grep -A3 "build vpflip_flight_consumer" $(CONSUMER_BUILD)/build.ninja | grep -q "vpflip_control\|vpflip_core"; then \
	  echo "consumer-test: the flight consumer links more than vpflip::flight"; exit 1; fi
	$(CONSUMER_BUILD)/vpflip_consumer
	$(CONSUMER_BUILD)/vpflip_flight_consumer

# Two workers: the suite's slow tests are independent processes' worth of work each.
PYTEST_WORKERS ?= $(JOBS)
py-test: install  ## the Python suite (pytest on every core; the benchmark smoke runs are in bench-smoke)
	MPLBACKEND=Agg $(PY) -m pytest -q -n $(PYTEST_WORKERS) -m "not bench" tests/python

test: cpp-test consumer-test py-test  ## install what is missing, then run every test (C++ and Python)
	@echo "all tests passed"

# The main job: the paper's runs and out/report.html. A second run refuses the non-empty out/
# (no silent overwrite): remove it, or pass DEMO_FLAGS=--force.
DEMO_FLAGS ?=
demo: install  ## install what is missing, then run the main job (vpflip reproduce --out out/ --animate)
	MPLBACKEND=Agg $(VENV)/bin/vpflip reproduce --out out/ --animate $(DEMO_FLAGS)
	@echo "open out/report.html (self-contained; report.md beside it, each run in out/<run>/)"

# Every benchmark runs a few iterations, so none rots (no timing is asserted): the C++ suite, the
# latency harness (with its zero-allocation check) and the Python benchmark scripts. CI runs it.
bench-smoke: install  ## build the benchmarks and smoke-run every one (C++ and Python)
	cmake -S . -B $(BUILD)/bench -G Ninja -DVPFLIP_BUILD_BENCH=ON -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD)/bench -j $(JOBS)
	$(BUILD)/bench/bench/vpflip_bench --benchmark_min_time=0.001 > /dev/null
	$(BUILD)/bench/bench/vpflip_latency --steps 2000 --require-zero-allocations
	VPFLIP_BENCH_BUILD=$(BUILD)/bench MPLBACKEND=Agg $(PY) -m pytest -q -n $(PYTEST_WORKERS) -m bench tests/python

# The C++ suite built by clang (Debian) under AddressSanitizer and UndefinedBehaviorSanitizer,
# in a tree of its own: any report (a leak included) stops the test that made it, so it fails.
# libomp: SUNDIALS's CMake package asks for OpenMP, which clang takes from LLVM's runtime.
SANITIZE_BUILD := $(BUILD)/sanitize
SANITIZE_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
sanitize: deps  ## the C++ suite under AddressSanitizer + UBSan (clang), failing on any report
	@$(MAKE) --no-print-directory deps APT_PACKAGES="clang libclang-rt-14-dev libomp-14-dev"
	cmake -S . -B $(SANITIZE_BUILD) -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVPFLIP_BUILD_TESTS=ON -DVPFLIP_PCH=OFF \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(SANITIZE_FLAGS)"
	cmake --build $(SANITIZE_BUILD) -j $(JOBS)
	cd $(SANITIZE_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS)

# The Python suite's tests of the compiled core through the module built under the same
# sanitizers, in the same tree as `make sanitize` (the core is compiled once for both). The
# interpreter is not instrumented, so ASan's runtime is preloaded into it; CPython keeps its
# interned objects to the end, which LeakSanitizer would report: leaks are left to the C++ suite.
# The package is assembled in $(SANITIZE_BUILD)/python (sources + the sanitized _core) and put
# first on PYTHONPATH, ahead of the installed wheel.
SANITIZE_PY_TESTS := tests/python/test_care.py tests/python/test_allocation.py tests/python/test_regulation.py \
  tests/python/test_so3.py tests/python/test_model.py tests/python/test_dre.py
SANITIZE_PY := $(SANITIZE_BUILD)/python
SANITIZE_PY_ENV = LD_PRELOAD=$$(clang++ -print-file-name=libclang_rt.asan-x86_64.so) \
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 PYTHONPATH=$(abspath $(SANITIZE_PY))
sanitize-python: install  ## the Python tests of the core through the module built under ASan + UBSan (clang)
	@$(MAKE) --no-print-directory deps APT_PACKAGES="clang libclang-rt-14-dev libomp-14-dev"
	cmake -S . -B $(SANITIZE_BUILD) -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVPFLIP_BUILD_TESTS=ON -DVPFLIP_PCH=OFF \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(SANITIZE_FLAGS)" \
	  -DCMAKE_SHARED_LINKER_FLAGS="$(SANITIZE_FLAGS)" \
	  -DVPFLIP_BUILD_PYTHON=ON -DPython_EXECUTABLE=$(abspath $(PY)) -Dpybind11_DIR=$$($(PY) -m pybind11 --cmakedir)
	cmake --build $(SANITIZE_BUILD) -j $(JOBS) --target _core
	rm -rf $(SANITIZE_PY) && mkdir -p $(SANITIZE_PY)
	cp -r python/vpflip $(SANITIZE_PY)/vpflip
	cp $(SANITIZE_BUILD)/_core*.so docs/readings.md $(SANITIZE_PY)/vpflip/
	@# the module under test must be the sanitized one, not the installed wheel's
	$(SANITIZE_PY_ENV) $(PY) -c "import sys, vpflip._core as c; \
	  sys.exit(0 if c.__file__.startswith('$(abspath $(SANITIZE_PY))') else 'not the sanitized module: ' + c.__file__)"
	$(SANITIZE_PY_ENV) MPLBACKEND=Agg \
	  $(PY) -m pytest -q -p no:cacheprovider -n $(PYTEST_WORKERS) $(SANITIZE_PY_TESTS)

# libFuzzer harnesses (fuzz/, a CMake project of its own) under ASan + UBSan, each for
# FUZZ_SECONDS from a copy of its committed corpus (fuzz/corpus/<harness>/, left unchanged). Any
# crash, sanitizer report, broken contract, timeout or out-of-memory fails the target; the input
# that caused it is kept as $(FUZZ_BUILD)/crashes/<harness>-crash-<sha1> (docs/reliability.md).
FUZZ_BUILD := $(BUILD)/fuzz
FUZZ_HARNESSES := fuzz_allocator fuzz_care fuzz_control_step
FUZZ_SECONDS ?= 30
fuzz: deps  ## build the libFuzzer harnesses (clang) and run each for FUZZ_SECONDS, failing on any crash
	@$(MAKE) --no-print-directory deps APT_PACKAGES="clang libclang-rt-14-dev libomp-14-dev"
	cmake -S fuzz -B $(FUZZ_BUILD) -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
	cmake --build $(FUZZ_BUILD) -j $(JOBS)
	@mkdir -p $(FUZZ_BUILD)/crashes
	@for h in $(FUZZ_HARNESSES); do \
	  rm -rf $(FUZZ_BUILD)/corpus/$$h && mkdir -p $(FUZZ_BUILD)/corpus/$$h && \
	  cp fuzz/corpus/$$h/* $(FUZZ_BUILD)/corpus/$$h/ && \
	  echo "fuzzing $$h for $(FUZZ_SECONDS) s (log: $(FUZZ_BUILD)/$$h.log)" && \
	  if ! $(FUZZ_BUILD)/$$h -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 \
	       -print_final_stats=1 -artifact_prefix=$(FUZZ_BUILD)/crashes/$$h- \
	       $(FUZZ_BUILD)/corpus/$$h > $(FUZZ_BUILD)/$$h.log 2>&1; then \
	    tail -n 60 $(FUZZ_BUILD)/$$h.log; echo "$$h: crash (input in $(FUZZ_BUILD)/crashes/)"; exit 1; \
	  fi; \
	  grep -E "^stat::number_of_executed_units|^Done" $(FUZZ_BUILD)/$$h.log; \
	done

# The C++ suite of the normal build ($(CPP_BUILD), built by install; ctest's tests are the
# cases of this one executable) under valgrind's memcheck: any invalid access, use of
# uninitialised memory or leak fails it (--error-exitcode). The executable runs once per core,
# each on a GoogleTest shard of the cases: valgrind's start-up and the suite's registration
# took about 10 s per ctest case here (over an hour for the suite), one pass of every case takes
# a few minutes. Excluded: the cases that check that the counting allocator (support/) sees
# allocations (the HeapCounter cases, and the tracker's no-allocation case, which checks its
# counter before trusting a zero); valgrind replaces operator new and malloc in the executable
# too, so the counter never runs under it (they run in make test and make sanitize).
MEMCHECK_OPTIONS := --error-exitcode=1 --leak-check=full --show-leak-kinds=definite,indirect,possible \
  --errors-for-leak-kinds=definite,indirect,possible --track-origins=yes
MEMCHECK_FILTER := -HeapCounter.*:DreTracker.UpdateAndScheduleEvaluationDoNotAllocate
memcheck: install  ## the C++ suite (build/cpp) under valgrind memcheck, failing on any report
	@$(MAKE) --no-print-directory deps APT_PACKAGES="valgrind"
	@mkdir -p $(BUILD)/memcheck
	@pids=""; for i in $$(seq 0 $$(($(JOBS) - 1))); do \
	  GTEST_TOTAL_SHARDS=$(JOBS) GTEST_SHARD_INDEX=$$i valgrind $(MEMCHECK_OPTIONS) \
	    --log-file=$(BUILD)/memcheck/shard-$$i.valgrind.log \
	    $(CPP_BUILD)/tests/cpp/vpflip_tests --gtest_brief=1 --gtest_filter='$(MEMCHECK_FILTER)' \
	    > $(BUILD)/memcheck/shard-$$i.log 2>&1 & pids="$$pids $$!"; \
	done; \
	status=0; for p in $$pids; do wait $$p || status=1; done; \
	for i in $$(seq 0 $$(($(JOBS) - 1))); do \
	  tail -n 3 $(BUILD)/memcheck/shard-$$i.log; grep -E "ERROR SUMMARY|definitely lost" $(BUILD)/memcheck/shard-$$i.valgrind.log; \
	done; \
	if [ $$status != 0 ]; then echo "memcheck: reports or failures (logs in $(BUILD)/memcheck/)"; exit 1; fi
# The control step on a Cortex-M7 (issue 15, docs/embedded.md): the image of embedded/, cross-compiled
# in float without exceptions, RTTI or heap, run under QEMU's mps2-an500 with semihosting;
# tools/embedded_report.py writes $(EMBEDDED_BUILD)/report.json (sizes, stack, the printed
# metrics) and fails when the image fails or the controller outgrows embedded/budget.json.
# The same flight code built for the host (embedded/host) must print the same floats, bit for bit;
# callgrind counts its step's instructions.
# The Debian packages: the compiler, newlib (with newlib-nano), libstdc++'s headers and libraries
# for newlib (Eigen includes <cmath>, <cstdlib>, <new>), QEMU's Arm machines, Eigen's headers,
# CMake, and valgrind for callgrind.
EMBEDDED_APT_PACKAGES := gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib \
  newlib-source qemu-system-arm libeigen3-dev cmake valgrind
EMBEDDED_BUILD := $(BUILD)/embedded
EMBEDDED_HOST_BUILD := $(BUILD)/embedded-host
# newlib's libm sources (Debian's newlib-source, the newlib the Arm libm is built from), for the
# host float twin with the image's float functions (embedded/host/newlib_libm.cmake).
EMBEDDED_NEWLIB := $(BUILD)/embedded-newlib
EMBEDDED_CMAKE := cmake -S embedded -B $(EMBEDDED_BUILD) \
  -DCMAKE_TOOLCHAIN_FILE=$(abspath cmake/toolchains/cortex-m7.cmake)
embedded-deps:  ## install the Arm cross toolchain and QEMU that are missing (apt, --no-install-recommends)
	@$(MAKE) --no-print-directory deps APT_PACKAGES="$(EMBEDDED_APT_PACKAGES)"

embedded: embedded-deps  ## build the Cortex-M7 image, run it under QEMU and its flight on the host, write build/embedded/report.json, check the budget
	rm -rf $(EMBEDDED_NEWLIB) && mkdir -p $(EMBEDDED_NEWLIB)
	tar -xJf $(firstword $(wildcard /usr/src/newlib/newlib-*.tar.xz)) -C $(EMBEDDED_NEWLIB) \
	  --strip-components=1 --wildcards '*/newlib/libm/math/*' '*/newlib/libm/common/*'
	$(EMBEDDED_CMAKE) -DVPFLIP_NEWLIB_LIBM_DIR=$(abspath $(EMBEDDED_NEWLIB))/newlib/libm
	cmake --build $(EMBEDDED_BUILD) -j $(JOBS)
	cmake -S embedded/host -B $(EMBEDDED_HOST_BUILD) \
	  -DVPFLIP_NEWLIB_LIBM_DIR=$(abspath $(EMBEDDED_NEWLIB))/newlib/libm
	cmake --build $(EMBEDDED_HOST_BUILD) -j $(JOBS)
	$(PYTHON) tools/embedded_report.py --build-dir $(EMBEDDED_BUILD) --budget embedded/budget.json \
	  --host-binary $(EMBEDDED_HOST_BUILD)/vpflip_flight_host \
	  --host-double-binary $(EMBEDDED_HOST_BUILD)/vpflip_flight_host_double \
	  --host-newlib-binary $(EMBEDDED_HOST_BUILD)/vpflip_flight_host_newlib

# Which sources of vpflip::control cross-compile with the image's flags, and which would need the
# heap, libstdc++'s throws, stdio or software doubles (tools/embedded_probe.py): about 9 minutes
# on 2 cores, so make embedded does not run it. Writes $(EMBEDDED_BUILD)/probe.json.
embedded-probe: embedded-deps  ## cross-compile each vpflip::control source alone for the M7 and say what blocks it
	$(EMBEDDED_CMAKE)
	$(PYTHON) tools/embedded_probe.py --build-dir $(EMBEDDED_BUILD) --jobs $(JOBS)

# The mutation run (tools/mutation_run.py): each mutant of the core's key lines built in
# build/mutation and run against the C++ suite and a fast Python subset; writes docs/mutation.md.
# About an hour on 2 cores, so neither make test nor .ci/run calls it. MUTANTS=A1,I2 re-runs some.
MUTANTS ?=
mutation: install  ## the mutation run over the core's key lines (long; writes docs/mutation.md)
	$(PY) tools/mutation_run.py --jobs $(JOBS) $(if $(MUTANTS),--only $(MUTANTS))

bench: deps  ## build (Release) and run the Google Benchmark suite
	cmake -S . -B $(BUILD)/bench -G Ninja -DVPFLIP_BUILD_BENCH=ON -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD)/bench -j $(JOBS)
	$(BUILD)/bench/bench/vpflip_bench

# BENCHMARKS.md from one command (bench/write_benchmarks.py): builds the benchmarks (Release) in
# the same folder as `make bench`, runs vpflip_bench, vpflip_latency, the TPBVP solves and
# bench/compare.py, and writes every figure with its target and the machine it ran on (and the
# before/after section when build/benchmarks/revisions.json is there: make bench-compare).
benchmarks: install  ## measure every figure and rewrite BENCHMARKS.md
	$(PY) bench/write_benchmarks.py --build-dir $(BUILD)/bench --jobs $(JOBS)

# The redesign must not make performance worse: bench/compare_revisions.py builds BENCH_BASE (the
# commit before it) and the working tree in build/revisions/ (folders of their own, incremental),
# measures the same figures at both, interleaved, then BENCHMARKS.md is rewritten with them
# (the section "Before and after the closed-loop redesign").
BENCH_BASE ?= 5d963e6
BENCH_REPEATS ?= 9
REVISIONS_JSON := $(BUILD)/benchmarks/revisions.json
bench-compare: install  ## measure the figures at the base commit and the working tree side by side, rewrite BENCHMARKS.md
	$(PY) bench/compare_revisions.py --base $(BENCH_BASE) --repeats $(BENCH_REPEATS) --jobs $(JOBS) \
	  --json $(REVISIONS_JSON)
	$(PY) bench/write_benchmarks.py --build-dir $(BUILD)/bench --jobs $(JOBS) --revisions-json $(REVISIONS_JSON)

clean:  ## remove build/, .venv/ and out/
	rm -rf $(BUILD) $(VENV) out

# Regenerate the type stubs of the compiled module (python/vpflip/_core.pyi) from the build.
stubs: install  ## regenerate python/vpflip/_core.pyi from the compiled module
	$(PIP) install -q pybind11-stubgen
	rm -rf $(BUILD)/stubs
	cd $(BUILD) && ../$(VENV)/bin/pybind11-stubgen vpflip._core -o stubs --numpy-array-use-type-var 2>/dev/null || \
	  ../$(VENV)/bin/pybind11-stubgen vpflip._core -o stubs
	$(PY) tools/merge_stubs.py $(BUILD)/stubs/vpflip/_core python/vpflip/_core.pyi

# Regenerate docs/scenarios.md from the scenario schema (a test checks it is current).
docs: install  ## regenerate docs/scenarios.md from the scenario schema
	$(PY) -c "from vpflip.scenario import schema_markdown; print(schema_markdown(), end='')" > docs/scenarios.md.tmp
	mv docs/scenarios.md.tmp docs/scenarios.md

# The README's gallery: three figures and the regulation animation from a fresh reproduction.
GALLERY := docs/gallery
gallery: install  ## regenerate the README's gallery (docs/gallery/) from a fresh reproduction
	rm -rf $(BUILD)/gallery
	MPLBACKEND=Agg $(VENV)/bin/vpflip reproduce --out $(BUILD)/gallery --animate --quiet
	mkdir -p $(GALLERY)
	cp $(BUILD)/gallery/figures/fig13_orientation_compare.png $(BUILD)/gallery/tracking/figures/fig07_path3d.png \
	  $(BUILD)/gallery/regulation-geometric/figures/fig17_blades.png $(BUILD)/gallery/animation_regulation.gif $(GALLERY)/
