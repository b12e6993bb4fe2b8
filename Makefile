# The two commands of the README:
#   make demo   builds every example into examples/build/ and lists what it wrote
#   make test   runs the whole test suite (what CI runs)
# Both set up everything first (scripts/setup.sh: Debian packages, .venv).

VENV ?= .venv
SETUP := $(VENV)/.matc-setup
MATC := $(abspath $(VENV))/bin/matc

.PHONY: setup demo test bench lint clean

setup: $(SETUP)

$(SETUP): pyproject.toml scripts/setup.sh
	VENV=$(VENV) bash scripts/setup.sh

demo: $(SETUP)
	$(MAKE) -C examples MATC=$(MATC)
	@echo "Built:" && find examples/build -type f | sort

test: $(SETUP)
	$(VENV)/bin/python -m pytest

bench: $(SETUP)
	$(VENV)/bin/python bench/compile.py

lint: $(SETUP)
	$(VENV)/bin/ruff check compiler lsp tests bench scripts
	$(VENV)/bin/ruff format --check compiler lsp tests bench scripts
	$(VENV)/bin/mypy

clean:
	rm -rf examples/build
