# xjoint: make demo (the main job on the built-in presets), make test (every test).
PYTHON ?= python3.11
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: help demo test test-rust test-python test-c lint bench bench-c build clean

help:  ## list the targets
	@grep -E '^[a-z-]+:.*## ' Makefile | sed 's/:.*## /\t/'

$(STAMP): pyproject.toml Makefile
	@command -v $(PYTHON) >/dev/null || { echo "error: $(PYTHON) not found (set PYTHON=...)"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "maturin>=1.7,<2" "numpy>=1.26" "matplotlib>=3.8" "pytest>=8" "mypy>=1.10" "control>=0.10" "scipy>=1.11" "ruff>=0.6" "dask[distributed]>=2024.1" "pyarrow>=15" "mujoco>=4.1,<5" "selenium>=4.20" "hypothesis>=6.100" "tomli-w>=1.0"
	@# the report's browser test drives Debian's headless Chromium (no browser download)
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver; \
	  else echo "error: the report's browser test needs Debian's chromium and chromium-driver (sudo apt-get install chromium chromium-driver)"; exit 1; fi; }
	@# MuJoCo's offscreen pictures use EGL with Mesa's software renderer (no display)
	@ldconfig -p | grep -q libEGL_mesa || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri; \
	  else echo "error: MuJoCo's offscreen rendering needs Mesa's EGL (sudo apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri)"; exit 1; fi; }
	touch $(STAMP)

build: $(STAMP)  ## build the Rust extension into the virtual environment
	VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/maturin develop --release --quiet

demo: build  ## write report/ for every built-in preset (and the C ABI's latency, measured first)
	cargo build --release -p xjoint-c
	@command -v gcc >/dev/null || { apt-get update && apt-get install -y gcc; }
	mkdir -p target/c report
	gcc -std=c11 -O2 -Wall -Wextra -Werror -Icrates/xjoint-c/include examples/c/rt_latency.c $(C_LIBS) -o target/c/xjoint-rt-latency
	./target/c/xjoint-rt-latency --steps 100000 --csv report/c-latency.csv --histogram report/c-latency-hist.csv > /dev/null
	$(VENV)/bin/xjoint report -o report
	@echo "report written: report/index.html"

test-rust:  ## cargo tests of the core
	cargo test --release -p xjoint

test-python: build  ## pytest (API, CLI, docstrings, type stub)
	$(PY) -m pytest -q
	$(PY) -m mypy.stubtest xjoint._native --ignore-missing-stub

lint: $(STAMP)  ## house rules: rustfmt, clippy (warnings are errors), ruff, mypy
	cargo fmt --all -- --check
	cargo clippy --release -p xjoint -p xjoint-py -p xjoint-c --all-targets -- -D warnings
	$(PY) -m ruff check python benchmarks
	$(PY) -m mypy

test: lint test-rust test-python test-c  ## every test (house rules first)

# The C examples: compiled with the system's gcc against the static library, run under
# AddressSanitizer and UndefinedBehaviorSanitizer (any report fails them).
C_FLAGS := -std=c11 -D_DEFAULT_SOURCE -Wall -Wextra -Werror -O1 -g -fsanitize=address,undefined \
	-fno-sanitize-recover=all -fno-omit-frame-pointer -Icrates/xjoint-c/include
C_LIBS := target/release/libxjoint_c.a -lm -lpthread -ldl
C_TESTS := abi_errors fig11_loop
CXX_TESTS := ros2_control_skeleton twincat_cyclic

test-c: build  ## the C ABI: cargo tests of xjoint-c, C examples under ASan + UBSan, the C loop against simulate bit for bit
	cargo test --release -p xjoint-c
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

clean:
	rm -rf $(VENV) target report
