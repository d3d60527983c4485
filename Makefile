# xjoint: make demo (the main job on the built-in presets), make test (every test).
PYTHON ?= python3.11
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
MATURIN := VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/maturin
# What the wheel is built from: when one changes, `make wheel` builds it again.
WHEEL_SOURCES := Cargo.toml Cargo.lock pyproject.toml README.md LICENSE-MIT LICENSE-APACHE \
	$(shell find crates/xjoint/src crates/xjoint-py python/xjoint robots examples -type f \
	  \( -name '*.rs' -o -name '*.py' -o -name '*.pyi' -o -name '*.toml' -o -name py.typed \) \
	  -not -path 'python/xjoint/examples/*' 2>/dev/null)
WHEEL_STAMP := dist/.built
INSTALLED := $(VENV)/.wheel-installed

.PHONY: help demo test check test-rust test-python test-c test-wheel lint bench bench-c build dev wheel install docs clean

help:  ## list the targets
	@grep -E '^[a-z-]+:.*## ' Makefile | sed 's/:.*## /\t/'

$(STAMP): pyproject.toml Makefile
	@command -v $(PYTHON) >/dev/null || { echo "error: $(PYTHON) not found (set PYTHON=...)"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "maturin>=1.7,<2" "numpy>=1.26" "matplotlib>=3.8" "pytest>=8" "mypy>=1.10" "control>=0.10" "scipy>=1.11" "ruff>=0.6" "dask[distributed]>=2024.1" "pyarrow>=15" "mujoco>=4.1,<5" "selenium>=4.20" "hypothesis>=6.100" "tomli-w>=1.0" \
	  "sphinx==9.0.4" "furo==2025.12.19"
	@# the report's browser test drives Debian's headless Chromium (no browser download)
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver; \
	  else echo "error: the report's browser test needs Debian's chromium and chromium-driver (sudo apt-get install chromium chromium-driver)"; exit 1; fi; }
	@# MuJoCo's offscreen pictures use EGL with Mesa's software renderer (no display)
	@ldconfig -p | grep -q libEGL_mesa || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri; \
	  else echo "error: MuJoCo's offscreen rendering needs Mesa's EGL (sudo apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri)"; exit 1; fi; }
	touch $(STAMP)

# The wheel (abi3: one file for every CPython >= 3.11) and the sdist, into dist/. The scenario
# and study files go into the package (xjoint/examples/) for the time of the build only.
$(WHEEL_STAMP): $(WHEEL_SOURCES) | $(STAMP)
	rm -rf dist python/xjoint/examples
	mkdir -p python/xjoint/examples/studies
	cp examples/*.toml python/xjoint/examples/
	cp examples/studies/*.toml python/xjoint/examples/studies/
	$(MATURIN) build --release --out dist && $(MATURIN) sdist --out dist; \
	  status=$$?; rm -rf python/xjoint/examples; exit $$status
	touch $(WHEEL_STAMP)

wheel: $(WHEEL_STAMP)  ## build the wheel and the sdist into dist/
	@ls -l dist/

# The wheel installed into .venv as a user gets it (not editable): what demo and the tests run.
$(INSTALLED): $(WHEEL_STAMP)
	$(PY) -m pip install --quiet --force-reinstall --no-deps dist/xjoint-*.whl
	touch $(INSTALLED)

install: $(INSTALLED)  ## install the built wheel into .venv

build: install

dev: $(STAMP)  ## developers: an editable build into .venv (maturin develop; make install goes back to the wheel)
	rm -f $(INSTALLED)
	$(MATURIN) develop --release --quiet

demo: install  ## write report/ for every built-in preset (and the C ABI's latency, measured first)
	cargo build --release -p xjoint-c
	@command -v gcc >/dev/null || { apt-get update && apt-get install -y gcc; }
	mkdir -p target/c report
	gcc -std=c11 -O2 -Wall -Wextra -Werror -Icrates/xjoint-c/include examples/c/rt_latency.c $(C_LIBS) -o target/c/xjoint-rt-latency
	./target/c/xjoint-rt-latency --steps 100000 --csv report/c-latency.csv --histogram report/c-latency-hist.csv > /dev/null
	$(VENV)/bin/xjoint report -o report
	@echo "report written: report/index.html"

# The lib's and the integration tests' binaries, then the doc tests; the examples are not linked
# here (clippy --all-targets checks them), each would be one more LTO link of the whole core.
# The core and the C ABI in one invocation: cargo resolves the shared dependencies' features once
# (with both crates' dev-dependencies), so the core is compiled once for both test suites; run
# alone, the C ABI's tests would compile the core again with other features (about 4 minutes here).
RUST_TEST_PACKAGES := -p xjoint -p xjoint-c
test-rust:  ## cargo tests of the core and of the C ABI's crate
	cargo test --release $(RUST_TEST_PACKAGES) --lib --tests
	cargo test --release $(RUST_TEST_PACKAGES) --doc

# python/tests, and the docstring examples of the installed package (--pyargs xjoint: the
# wheel's modules in .venv, not python/xjoint, which has no extension in a clean checkout).
test-python: install  ## pytest against the installed wheel (API, CLI, docstrings, report, wheel in a fresh venv), type stub
	$(PY) -m pytest -q python/tests --pyargs xjoint
	$(PY) -m mypy.stubtest xjoint._native --ignore-missing-stub

test-wheel: install  ## the wheel's file list, and the wheel in a fresh venv without Rust (smoke script)
	$(PY) -m pytest -q -m wheel python/tests/test_wheel.py

check: install  ## a fast subset while iterating: rustfmt, ruff, mypy, the core's unit tests, pytest without the slow and wheel tests
	cargo fmt --all -- --check
	$(PY) -m ruff check python benchmarks docs
	$(PY) -m mypy
	cargo test --release -p xjoint --lib
	$(PY) -m pytest -q -x -m "not slow and not wheel" --ignore=python/tests/test_fuzz.py python/tests --pyargs xjoint

lint: $(STAMP)  ## house rules: rustfmt, clippy (warnings are errors), ruff, mypy
	cargo fmt --all -- --check
	cargo clippy --release -p xjoint -p xjoint-py -p xjoint-c --all-targets -- -D warnings
	$(PY) -m ruff check python benchmarks docs
	$(PY) -m mypy

test: lint test-rust test-python test-c docs  ## every test (house rules first; the docs and their tutorials last)

# The C examples: compiled with the system's gcc against the static library, run under
# AddressSanitizer and UndefinedBehaviorSanitizer (any report fails them).
C_FLAGS := -std=c11 -D_DEFAULT_SOURCE -Wall -Wextra -Werror -O1 -g -fsanitize=address,undefined \
	-fno-sanitize-recover=all -fno-omit-frame-pointer -Icrates/xjoint-c/include
C_LIBS := target/release/libxjoint_c.a -lm -lpthread -ldl
C_TESTS := abi_errors fig11_loop
CXX_TESTS := ros2_control_skeleton twincat_cyclic

test-c: build  ## the C ABI: C examples under ASan + UBSan, the C loop against simulate bit for bit (its cargo tests: test-rust)
	cargo build --release -p xjoint-c
	@command -v gcc >/dev/null && command -v g++ >/dev/null || { apt-get update && apt-get install -y gcc g++; }
	mkdir -p target/c
	for t in $(C_TESTS); do gcc $(C_FLAGS) examples/c/$$t.c $(C_LIBS) -o target/c/$$t || exit 1; done
	for t in $(CXX_TESTS); do g++ $(subst -std=c11,-std=c++17,$(C_FLAGS)) examples/c/$$t.cpp $(C_LIBS) -o target/c/$$t || exit 1; done
	./target/c/abi_errors
	./target/c/fig11_loop target/c/fig11.csv
	$(PY) examples/c/compare_fig11.py target/c/fig11.csv
	$(PY) examples/c/compare_python_step.py target/release/libxjoint_c.so
	./target/c/ros2_control_skeleton
	./target/c/twincat_cyclic

bench-c: $(STAMP)  ## xjoint-rt-latency: 10^6 timed steps per controller through the C ABI, plain and with mlockall + SCHED_FIFO
	cargo build --release -p xjoint-c
	mkdir -p target/c
	gcc -std=c11 -O2 -Wall -Wextra -Werror -Icrates/xjoint-c/include examples/c/rt_latency.c $(C_LIBS) -o target/c/xjoint-rt-latency
	./target/c/xjoint-rt-latency --csv target/c/latency_plain.csv --histogram target/c/latency_hist.csv
	./target/c/xjoint-rt-latency --rt --csv target/c/latency_rt.csv
	$(PY) examples/c/plot_latency.py target/c/latency_hist.csv target/c/latency_hist.png

bench: build  ## criterion benchmarks of the core and the Python benchmark script
	cargo bench -p xjoint --bench model
	cargo bench -p xjoint --bench statics
	cargo bench -p xjoint --bench control
	cargo bench -p xjoint --bench stability
	cargo bench -p xjoint --bench sim
	$(PY) benchmarks/bench_api.py
	$(PY) benchmarks/bench_stability.py
	$(PY) benchmarks/bench_sim.py
	$(MAKE) bench-c

# The documentation: Sphinx (autodoc + napoleon, furo), warnings are errors. The tutorials run
# first (docs/tutorials/*.py write the pictures their pages show), the format pages are
# generated from the code that reads them (docs/generate.py, which then checks that the site
# documents every public function and class), the Rust API is cargo doc's, linked; the pages
# are opened in headless Chromium (docs/screenshots.py: pictures load, screenshots saved).
docs: install  ## the HTML documentation into docs/_build/html (runs the tutorials)
	rm -rf docs/_build/html docs/_generated
	mkdir -p docs/_generated/tutorials
	cd docs/_generated/tutorials && for t in ../../tutorials/*.py; do \
	  echo "tutorial $$t"; MPLBACKEND=Agg $(abspath $(PY)) $$t || exit 1; done
	$(PY) docs/generate.py docs/_generated
	cargo doc --release --no-deps -p xjoint
	$(PY) -m sphinx -W --keep-going -q -b html docs docs/_build/html
	$(PY) docs/generate.py --check docs/_build/html
	cp -r target/doc docs/_build/html/rust
	$(PY) docs/screenshots.py docs/_build/html docs/_build/screenshots
	@echo "documentation written: docs/_build/html/index.html"

clean:
	rm -rf $(VENV) target report dist docs/_build docs/_generated
