# Set-up is part of every target: a missing .venv is created and the package installed into it.
PY ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
MLFLOW_DB := sqlite:///$(CURDIR)/outputs/mlflow.db

UI_PORT ?= 5000
SERVER_PORT ?= 5001
# The local Solver API service (emulated QPUs): make sapi SAPI_PORT=8765 SAPI_TOKEN=local-secret
SAPI_PORT ?= 8765
SAPI_TOKEN ?= local-secret
# A PostgreSQL backend instead: make server SERVER_BACKEND=postgresql://user:pass@localhost/mlflow
SERVER_BACKEND ?= sqlite:///$(CURDIR)/outputs/server/mlflow.db
# Where the server keeps artifacts (a server of its own elsewhere: make server SERVER_ARTIFACTS=/abs/dir)
SERVER_ARTIFACTS ?= $(CURDIR)/outputs/server/artifacts

.PHONY: install run lint test test-all docs docs-serve ui server sapi postgres ray bench clean

$(BIN)/python:
	$(PY) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $@

install: $(STAMP)

run: install
	$(BIN)/atmexp

# The house rules: the pipeline's layers (the import contract in pyproject.toml), lint and format.
lint: install
	$(BIN)/lint-imports
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint
	$(BIN)/python -m pytest -q

test-all: lint
	$(BIN)/python -m pytest -q -m "slow or not slow"

# The documentation site (mkdocs.yml) into site/; a broken link or API reference fails the build.
docs: install
	$(BIN)/mkdocs build --strict

docs-serve: install
	$(BIN)/mkdocs serve

ui: install
	$(BIN)/python -m atmexp.tracking.ui --backend-store-uri $(MLFLOW_DB) --host 127.0.0.1 --port $(UI_PORT)

server: install
	mkdir -p outputs/server '$(SERVER_ARTIFACTS)'
	$(BIN)/mlflow server --backend-store-uri '$(SERVER_BACKEND)' --artifacts-destination '$(SERVER_ARTIFACTS)' \
		--host 127.0.0.1 --port $(SERVER_PORT)

sapi: install
	$(BIN)/python -m atmexp.sapi --host 127.0.0.1 --port $(SAPI_PORT) --token '$(SAPI_TOKEN)'

# PostgreSQL for `make server SERVER_BACKEND=postgresql://...`: Debian's server package (apt-get, as
# root, once) and the driver (psycopg2-binary, the extra `postgres`) in .venv. Safe to rerun.
postgres: $(VENV)/.postgres-stamp
	@if dpkg-query -W -f='$${Status}' postgresql 2>/dev/null | grep -q 'install ok installed'; then \
		echo "postgresql: installed"; \
	else \
		apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends postgresql; \
	fi

$(VENV)/.postgres-stamp: pyproject.toml $(STAMP)
	$(BIN)/python -m pip install -q -e '.[postgres]'
	touch $@

# Ray into .venv (the extra `ray`), for `hydra/launcher=atmexp_ray`. Safe to rerun.
ray: $(VENV)/.ray-stamp

$(VENV)/.ray-stamp: pyproject.toml $(STAMP)
	$(BIN)/python -m pip install -q -e '.[ray]'
	touch $@

bench: install
	@for f in bench/bench_*.py; do echo "== $$f"; $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) multirun .pytest_cache site
