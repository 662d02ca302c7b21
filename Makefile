# Two entry points (README): `make demo` and `make test`. Both run the
# idempotent set-up first, so a fresh clone needs nothing else.
VENV := .venv
BIN := $(VENV)/bin
OUT ?= out/demo

.PHONY: setup demo test benchmark

setup:
	@bash scripts/setup.sh

demo: setup
	$(BIN)/grasplab demo --out $(OUT)

# Byte-compiled modules are written and reused even where the environment says not to
# write them (PYTHONDONTWRITEBYTECODE): every test subprocess and worker would otherwise
# compile grasplab and pytest's plugins again (0.3-1.2 CPU s each). No PYTHONPYCACHEPREFIX:
# with one, Python ignores the .pyc files pip wrote into site-packages and every package
# (torch, scipy, ray, ...) is compiled again in a fresh clone (~8 CPU s per cold process).
test: setup
	env -u PYTHONDONTWRITEBYTECODE $(BIN)/python -m pytest -q -n 2 --dist loadgroup

benchmark: setup
	$(BIN)/python benchmarks/world.py
	$(BIN)/python benchmarks/dft.py
	$(BIN)/python benchmarks/neurodynamics.py
	$(BIN)/python benchmarks/demonstration.py
	$(BIN)/python benchmarks/neuroevolution.py
	$(BIN)/python benchmarks/neat_network.py
	$(BIN)/python benchmarks/startup.py
