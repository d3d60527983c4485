# xjoint: make demo (the main job on the built-in presets), make test (every test).
PYTHON ?= python3.11
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
MATURIN := VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/maturin
# What the wheel is built from: when one changes, `make wheel` builds it again.
WHEEL_SOURCES := Cargo.toml Cargo.lock rust-toolchain.toml pyproject.toml README.md LICENSE-MIT LICENSE-APACHE \
	$(shell find crates/xjoint/src crates/xjoint-py python/xjoint robots examples -type f \
	  \( -name '*.rs' -o -name '*.py' -o -name '*.pyi' -o -name '*.toml' -o -name py.typed \) \
	  -not -path 'python/xjoint/examples/*' 2>/dev/null)
WHEEL_STAMP := dist/.built
INSTALLED := $(VENV)/.wheel-installed

SYSTEM_PACKAGES := tools/system-packages.sh

.PHONY: lock lock-check help demo test check test-rust test-python test-c test-wheel lint bench bench-c build dev wheel install docs clean vendor

help:  ## list the targets
	@grep -E '^[a-z-]+:.*## ' Makefile | sed 's/:.*## /\t/'

# The development environment, exactly as requirements.lock pins it (versions and hashes): uv is
# bootstrapped from its own pin in the lock (hash-checked, into target/uv/), then syncs .venv to
# the lock, removing whatever is not in it. pyproject.toml keeps the ranges; `make lock` compiles
# the lock from them, and nothing is installed from a lock that disagrees with pyproject.toml.
LOCK := requirements.lock
BOOT_UV := target/uv/bin/uv
UV_RUN := UV_NO_CONFIG=1 $(BOOT_UV)

$(BOOT_UV): $(LOCK)
	@command -v $(PYTHON) >/dev/null || { echo "error: $(PYTHON) not found (set PYTHON=...)"; exit 1; }
	$(PYTHON) tools/lock.py check
	rm -rf target/uv && mkdir -p target && $(PYTHON) -m venv target/uv
	$(PYTHON) tools/lock.py pin uv > target/uv/uv.txt
	target/uv/bin/python -m pip install --quiet --require-hashes --no-deps -r target/uv/uv.txt

$(STAMP): pyproject.toml $(LOCK) $(BOOT_UV)
	$(PYTHON) tools/lock.py check
	$(PYTHON) -m venv --clear $(VENV)
	$(UV_RUN) pip sync --quiet --python $(PY) --require-hashes $(LOCK)
	touch $(STAMP)

lock-check:  ## refuse a requirements.lock that disagrees with pyproject.toml (the first step of make test)
	@$(PYTHON) tools/lock.py check

lock:  ## compile requirements.lock from pyproject.toml's ranges (an upgrade: then make test, and commit both)
	@test -x $(BOOT_UV) || { rm -rf target/uv && mkdir -p target && $(PYTHON) -m venv target/uv && \
	  { $(PYTHON) tools/lock.py pin uv > target/uv/uv.txt 2>/dev/null && \
	    target/uv/bin/python -m pip install --quiet --require-hashes --no-deps -r target/uv/uv.txt || \
	    target/uv/bin/python -m pip install --quiet uv; }; }
	$(PYTHON) tools/lock.py write --uv $(BOOT_UV)
	@echo "now: make test, then commit pyproject.toml and requirements.lock together"

# Rust: every cargo call runs the toolchain that rust-toolchain.toml pins, with Cargo.lock as it is
# (--locked); tools/rust-toolchain.sh makes sure that toolchain is there first.
RUST_STAMP := target/.toolchain-$(shell sed -n 's/^channel *= *"\(.*\)"/\1/p' rust-toolchain.toml)
$(RUST_STAMP): rust-toolchain.toml
	tools/rust-toolchain.sh
	mkdir -p target && touch $@

# The 3D player's JavaScript, vendored at build time: three.js and its OrbitControls at the exact
# versions and integrity hashes of web/package-lock.json, installed by `npm ci` (no install
# scripts) into target/web/ and bundled by esbuild (pinned in the same lock) into one classic
# script, XJOINT_THREE, that the player inlines (only the names web/three-entry.js exports). In a
# checkout xjoint.view3d reads it from target/web/; the wheel carries it (below).
WEB := target/web
PLAYER_JS := $(WEB)/xjoint-three.js
$(PLAYER_JS): web/package.json web/package-lock.json web/three-entry.js
	$(SYSTEM_PACKAGES) web
	rm -rf $(WEB) && mkdir -p $(WEB)
	cp web/package.json web/package-lock.json web/three-entry.js $(WEB)/
	cd $(WEB) && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error
	cd $(WEB) && node_modules/.bin/esbuild three-entry.js --bundle --minify --format=iife --global-name=XJOINT_THREE \
	  --legal-comments=eof --target=es2020 --log-level=warning --outfile=xjoint-three.js.tmp
	cp $(WEB)/node_modules/three/LICENSE $(WEB)/three-LICENSE
	mv $(WEB)/xjoint-three.js.tmp $@

vendor: $(PLAYER_JS)  ## the 3D player's three.js bundle into target/web/ (npm ci from web/package-lock.json, esbuild)

# The wheel (abi3: one file for every CPython >= 3.11) and the sdist, into dist/. The scenario
# and study files go into the package (xjoint/examples/), the 3D player's script and three.js's
# licence into xjoint/_vendor/, for the time of the build only.
$(WHEEL_STAMP): $(WHEEL_SOURCES) $(PLAYER_JS) $(RUST_STAMP) | $(STAMP)
	rm -rf dist python/xjoint/examples python/xjoint/_vendor
	mkdir -p python/xjoint/examples/studies python/xjoint/_vendor
	cp examples/*.toml python/xjoint/examples/
	cp examples/studies/*.toml python/xjoint/examples/studies/
	cp $(PLAYER_JS) $(WEB)/three-LICENSE python/xjoint/_vendor/
	$(MATURIN) build --release --locked --out dist && $(MATURIN) sdist --out dist; \
	  status=$$?; rm -rf python/xjoint/examples python/xjoint/_vendor; exit $$status
	touch $(WHEEL_STAMP)

wheel: $(WHEEL_STAMP)  ## build the wheel and the sdist into dist/
	@ls -l dist/

# The wheel installed into .venv as a user gets it (not editable): what demo and the tests run.
$(INSTALLED): $(WHEEL_STAMP) $(STAMP)
	$(UV_RUN) pip install --quiet --python $(PY) --reinstall --no-deps dist/xjoint-*.whl
	touch $(INSTALLED)

install: $(INSTALLED)  ## install the built wheel into .venv

build: install

dev: $(STAMP) $(PLAYER_JS)  ## developers: an editable build into .venv (maturin develop; make install goes back to the wheel)
	rm -f $(INSTALLED)
	$(MATURIN) develop --release --quiet

demo: install $(RUST_STAMP)  ## write report/ for every built-in preset (and the C ABI's latency, measured first); fails over 25 MB
	$(SYSTEM_PACKAGES) demo
	cargo build --release --locked -p xjoint-c
	mkdir -p target/c report
	gcc -std=c11 -O2 -Wall -Wextra -Werror -Icrates/xjoint-c/include examples/c/rt_latency.c $(C_LIBS) -o target/c/xjoint-rt-latency
	./target/c/xjoint-rt-latency --steps 100000 --csv report/c-latency.csv --histogram report/c-latency-hist.csv > /dev/null
	$(VENV)/bin/xjoint report -o report
	@$(PY) -c "from xjoint.report._output import check_budget; print(check_budget('report'))"
	@echo "report written: report/index.html"

# The lib's and the integration tests' binaries, then the doc tests; the examples are not linked
# here (clippy --all-targets checks them), each would be one more LTO link of the whole core.
# The core and the C ABI in one invocation: cargo resolves the shared dependencies' features once
# (with both crates' dev-dependencies), so the core is compiled once for both test suites; run
# alone, the C ABI's tests would compile the core again with other features (about 4 minutes here).
RUST_TEST_PACKAGES := -p xjoint -p xjoint-c
test-rust: $(RUST_STAMP)  ## cargo tests of the core and of the C ABI's crate
	cargo test --release --locked $(RUST_TEST_PACKAGES) --lib --tests
	cargo test --release --locked $(RUST_TEST_PACKAGES) --doc

# python/tests, and the docstring examples of the installed package (--pyargs xjoint: the
# wheel's modules in .venv, not python/xjoint, which has no extension in a clean checkout).
# pytest-xdist runs them on PYTEST_WORKERS processes (the two Dask modules share one: xdist_group).
PYTEST_WORKERS ?= 2
test-python: install  ## pytest against the installed wheel (API, CLI, docstrings, report, wheel in a fresh venv), type stub
	$(SYSTEM_PACKAGES) test
	$(PY) -m pytest -q -n $(PYTEST_WORKERS) --dist loadgroup --maxschedchunk 2 --durations=12 python/tests --pyargs xjoint
	$(PY) -m mypy.stubtest xjoint._native --ignore-missing-stub

test-wheel: install  ## the wheel's file list, and the wheel in a fresh venv without Rust (smoke script)
	$(PY) -m pytest -q -m wheel python/tests/test_wheel.py

check: install $(RUST_STAMP)  ## a fast subset while iterating: rustfmt, ruff, mypy, the core's unit tests, pytest without the slow and wheel tests
	cargo fmt --all -- --check
	$(PY) -m ruff check python benchmarks docs tools matlab
	$(PY) -m mypy
	cargo test --release --locked -p xjoint --lib
	$(PY) -m pytest -q -x -m "not slow and not wheel" --ignore=python/tests/test_fuzz.py python/tests --pyargs xjoint

lint: $(STAMP) $(RUST_STAMP)  ## house rules: rustfmt, clippy (warnings are errors), ruff, mypy
	cargo fmt --all -- --check
	cargo clippy --release --locked -p xjoint -p xjoint-py -p xjoint-c --all-targets -- -D warnings
	$(PY) -m ruff check python benchmarks docs tools matlab
	$(PY) -m mypy

test: lock-check lint test-rust test-python test-c test-matlab docs bench-guard  ## every test (the lock first, house rules next; the docs and their tutorials last)

# The C examples: compiled with the system's gcc against the static library, run under
# AddressSanitizer and UndefinedBehaviorSanitizer (any report fails them).
C_FLAGS := -std=c11 -D_DEFAULT_SOURCE -Wall -Wextra -Werror -O1 -g -fsanitize=address,undefined \
	-fno-sanitize-recover=all -fno-omit-frame-pointer -Icrates/xjoint-c/include
C_LIBS := target/release/libxjoint_c.a -lm -lpthread -ldl
C_TESTS := abi_errors fig11_loop spatial_pick_place
CXX_TESTS := ros2_control_skeleton twincat_cyclic
# The random harness over the C ABI (crates/xjoint-c/tests/fuzz_abi.c): calls and seed; it prints
# a tally per entry point. 400,000 calls take about 10 s under the sanitizers here.
FUZZ_ABI_CALLS ?= 400000
FUZZ_ABI_SEED ?= 1

test-c: build $(RUST_STAMP)  ## the C ABI: C examples and a random harness under ASan + UBSan, the C loop against simulate bit for bit (its cargo tests: test-rust)
	$(SYSTEM_PACKAGES) test
	cargo build --release --locked -p xjoint-c
	mkdir -p target/c
	for t in $(C_TESTS); do gcc $(C_FLAGS) examples/c/$$t.c $(C_LIBS) -o target/c/$$t || exit 1; done
	for t in $(CXX_TESTS); do g++ $(subst -std=c11,-std=c++17,$(C_FLAGS)) examples/c/$$t.cpp $(C_LIBS) -o target/c/$$t || exit 1; done
	./target/c/abi_errors
	gcc $(C_FLAGS) crates/xjoint-c/tests/fuzz_abi.c $(C_LIBS) -o target/c/fuzz_abi
	./target/c/fuzz_abi $(FUZZ_ABI_CALLS) $(FUZZ_ABI_SEED)
	./target/c/fig11_loop examples/seed000-fig11-phfmc-wall.toml target/c/fig11.csv
	$(PY) examples/c/compare_fig11.py target/c/fig11.csv
	$(PY) examples/c/compare_python_step.py target/release/libxjoint_c.so
	$(PY) examples/c/compare_spatial.py target/c/spatial_pick_place target/c/spatial.csv
	./target/c/ros2_control_skeleton
	./target/c/twincat_cyclic

# MATLAB and Octave: the MEX gateway (matlab/xjoint_mex.c, one C source over the C ABI's static
# library) and the +xjoint package. `make matlab` assembles the download folder target/matlab/xjoint/
# (the gateway built for Octave on Linux x86-64, +xjoint/, the examples, the C source, header and
# static library with build_mex.m for MATLAB's mex, a README) and its archive, also copied into
# dist/ beside the wheel. `make test-matlab` compares it with the Python API bit for bit on the
# cases matlab/tests/make_cases.py writes, tries bad inputs, and runs the examples in Octave.
MATLAB_DIR := target/matlab/xjoint
MATLAB_ARCHIVE := target/matlab/xjoint-matlab-linux-x86_64.tar.gz
MEX_SOURCES := matlab/xjoint_mex.c crates/xjoint-c/include/xjoint.h $(wildcard matlab/+xjoint/*.m) $(wildcard examples/matlab/*.m)
OCTAVE := octave-cli --no-gui --norc --no-history --quiet
# The gateway's allocation counter (test_no_alloc.m): the C allocator's entry points wrapped at link time.
MEX_COUNTER := -DXJOINT_MEX_COUNT_ALLOCATIONS \
  -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=posix_memalign,--wrap=aligned_alloc
.PHONY: matlab test-matlab bench-matlab
matlab: $(RUST_STAMP)  ## the MATLAB / Octave download: target/matlab/xjoint/ and its .tar.gz (also into dist/)
	$(SYSTEM_PACKAGES) octave
	cargo build --release --locked -p xjoint-c
	rm -rf $(MATLAB_DIR) && mkdir -p $(MATLAB_DIR)/examples $(MATLAB_DIR)/src
	mkoctfile --mex -O2 -Wall -Wextra -Icrates/xjoint-c/include $(MEX_COUNTER) matlab/xjoint_mex.c target/release/libxjoint_c.a \
	  -lm -lpthread -ldl -o $(MATLAB_DIR)/xjoint_mex.mex
	rm -f xjoint_mex.o
	cp -r matlab/+xjoint matlab/README.md matlab/build_mex.m $(MATLAB_DIR)/
	cp examples/matlab/*.m $(MATLAB_DIR)/examples/ && cp examples/seed000-fig11-phfmc-wall.toml $(MATLAB_DIR)/
	cp matlab/xjoint_mex.c crates/xjoint-c/include/xjoint.h target/release/libxjoint_c.a LICENSE-MIT LICENSE-APACHE $(MATLAB_DIR)/src/
	tar -C target/matlab -czf $(MATLAB_ARCHIVE) xjoint
	mkdir -p dist && cp $(MATLAB_ARCHIVE) dist/
	@echo "MATLAB / Octave download: $(MATLAB_DIR) ($(MATLAB_ARCHIVE))"

test-matlab: install matlab  ## the MEX gateway in Octave: bit for bit against the Python API, bad inputs (also under ASan + UBSan), no allocation in the step, the examples
	$(PY) matlab/tests/make_cases.py target/matlab/cases
	rm -rf target/matlab/figures && mkdir -p target/matlab/figures
	cd target/matlab && $(OCTAVE) --eval "warning('off', 'all'); graphics_toolkit('gnuplot'); addpath('$(abspath $(MATLAB_DIR))', \
	  '$(abspath matlab/tests)', '$(abspath examples/matlab)'); test_gateway('cases', 'figures'); test_no_alloc(1000); test_step_time(10000);"
	test -s target/matlab/figures/seed001_fig8.png && test -s target/matlab/figures/seed000_fig11.png
	@echo "the bad inputs again, the gateway built with AddressSanitizer and UndefinedBehaviorSanitizer (any report fails them)"
	rm -rf target/matlab/sanitized && mkdir -p target/matlab/sanitized
	CFLAGS="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all" \
	  LDFLAGS="-fsanitize=address,undefined" mkoctfile --mex -Icrates/xjoint-c/include matlab/xjoint_mex.c \
	  target/release/libxjoint_c.a -lm -lpthread -ldl -o target/matlab/sanitized/xjoint_mex.mex
	rm -f xjoint_mex.o
	cd target/matlab && LD_PRELOAD=$$(gcc -print-file-name=libasan.so) ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 $(OCTAVE) --eval "addpath('$(abspath target/matlab/sanitized)', \
	  '$(abspath $(MATLAB_DIR))', '$(abspath matlab/tests)'); test_gateway('');"

bench-matlab: matlab install  ## one controller step from Octave, Python and C (10^4 steps each)
	cd target/matlab && $(OCTAVE) --eval "addpath('$(abspath $(MATLAB_DIR))', '$(abspath matlab/tests)'); test_step_time(10000);"
	$(PY) matlab/tests/step_time.py 10000

bench-c: $(STAMP) $(RUST_STAMP)  ## xjoint-rt-latency: 10^6 timed steps per controller through the C ABI, plain and with mlockall + SCHED_FIFO
	cargo build --release --locked -p xjoint-c
	mkdir -p target/c
	gcc -std=c11 -O2 -Wall -Wextra -Werror -Icrates/xjoint-c/include examples/c/rt_latency.c $(C_LIBS) -o target/c/xjoint-rt-latency
	./target/c/xjoint-rt-latency --csv target/c/latency_plain.csv --histogram target/c/latency_hist.csv
	./target/c/xjoint-rt-latency --rt --csv target/c/latency_rt.csv
	$(PY) examples/c/plot_latency.py target/c/latency_hist.csv target/c/latency_hist.png

bench: build $(RUST_STAMP)  ## criterion benchmarks of the core and the Python benchmark script
	cargo bench --locked -p xjoint --bench model
	cargo bench --locked -p xjoint --bench statics
	cargo bench --locked -p xjoint --bench control
	cargo bench --locked -p xjoint --bench stability
	cargo bench --locked -p xjoint --bench sim
	$(PY) benchmarks/bench_api.py
	$(PY) benchmarks/bench_stability.py
	$(PY) benchmarks/bench_sim.py
	$(MAKE) bench-c

# The documentation: Sphinx (autodoc + napoleon, furo), warnings are errors. The tutorials run
# first (docs/tutorials/*.py write the pictures their pages show), the format pages are
# generated from the code that reads them (docs/generate.py, which then checks that the site
# documents every public function and class), the Rust API is cargo doc's, linked; the pages
# are opened in headless Chromium (docs/screenshots.py: pictures load, screenshots saved).
DOCS := target/docs
docs: install $(RUST_STAMP)  ## the HTML documentation into target/docs/html (runs the tutorials)
	$(SYSTEM_PACKAGES) test
	rm -rf $(DOCS) && mkdir -p $(DOCS)
	cp -r docs $(DOCS)/src
	mkdir -p $(DOCS)/src/_generated/tutorials
	cd $(DOCS)/src/_generated/tutorials && for t in $(abspath docs/tutorials)/*.py; do \
	  echo "tutorial $$t"; MPLBACKEND=Agg $(abspath $(PY)) $$t > $$(basename $$t .py)-stdout.txt || \
	  { cat $$(basename $$t .py)-stdout.txt; exit 1; }; done
	$(PY) docs/generate.py $(DOCS)/src/_generated
	cargo doc --release --locked --no-deps -p xjoint
	$(PY) -m sphinx -W --keep-going -q -b html $(DOCS)/src $(DOCS)/html
	$(PY) docs/generate.py --check $(DOCS)/html
	cp -r target/doc $(DOCS)/html/rust
	$(PY) docs/screenshots.py $(DOCS)/html $(DOCS)/screenshots
	@echo "documentation written: $(DOCS)/html/index.html"

clean:  ## remove everything make wrote (.venv, target/, dist/, report/)
	rm -rf $(VENV) target report dist

# Performance against the engine users would pick instead, and the instruction-count guard.
.PHONY: bench-mujoco
bench-mujoco: install $(RUST_STAMP)  ## xjoint's plant (C ABI) against MuJoCo's mj_step on the to_mjcf export: steps/s and accuracy per planar preset
	cargo build --release --locked -p xjoint-c
	$(PY) benchmarks/bench_mujoco.py --lib target/release/libxjoint_c.so --markdown

# The instruction-count guard (benchmarks/instruction_counts.py): the model evaluation, a PCTC
# step, a plant step and a 21 x 21 map counted by valgrind's callgrind against the committed
# baseline benchmarks/instruction_counts.json; more than 5 % more instructions fails.
# `make bench-baseline` rewrites the baseline, deliberately (commit it with the change).
.PHONY: bench-guard bench-baseline
ICOUNT_BIN := target/release/examples/instruction_counts
bench-guard: $(STAMP) $(RUST_STAMP)  ## instruction counts of the hot paths against benchmarks/instruction_counts.json (fails above +5 %)
	$(SYSTEM_PACKAGES) guard
	cargo build --release --locked -p xjoint --example instruction_counts
	$(PY) benchmarks/instruction_counts.py --binary $(ICOUNT_BIN)

bench-baseline: $(STAMP) $(RUST_STAMP)  ## rewrite benchmarks/instruction_counts.json from this machine's counts (a deliberate change)
	$(SYSTEM_PACKAGES) guard
	cargo build --release --locked -p xjoint --example instruction_counts
	$(PY) benchmarks/instruction_counts.py --binary $(ICOUNT_BIN) --update
