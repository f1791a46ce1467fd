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
	$(BIN)/beltdrive run examples/cepon2009_steady.toml --out out/cepon2009_steady --t-end 0.05

test: $(STAMP)
	$(BIN)/python -m pytest

clean:
	rm -rf $(VENV) out
