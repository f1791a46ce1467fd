PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/beltdrive run examples/cepon2009_steady.toml --out out/cepon2009_steady --t-end 0.05 --force
	$(BIN)/beltdrive plot out/cepon2009_steady
	$(BIN)/beltdrive animate out/cepon2009_steady --out out/cepon2009_steady/plots/drive.png

# The suite runs on TEST_WORKERS processes (pytest-xdist; CI's machine has 2 cores), a test file
# per worker (--dist loadfile keeps each file's module fixtures in one process).  Plain
# `pytest` stays serial.
TEST_WORKERS ?= 2

# The kernels are loaded or compiled once first (python -m beltdrive.kernel_cache), so that the
# workers (and the Dask workers of the sweep tests) load them instead of all compiling at once.
test: $(STAMP)
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 $(BIN)/python -m beltdrive.kernel_cache
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 \
		$(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadfile --durations=15

# One core (BLAS and Numba single-threaded): the issue's target machine.  BENCH_ARGS=--quick
# skips the three full 1.5 s runs and the 0.05 s trajectory check; --skip-compile keeps the
# previous cold-compilation numbers instead of re-measuring them (minutes on a loaded machine).
bench: $(STAMP)
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 NUMBA_NUM_THREADS=1 \
		$(BIN)/python benchmarks/bench.py $(BENCH_ARGS)

clean:
	rm -rf $(VENV) out
