# Two entry points for a fresh clone (see README "Quick start"):
#   make walk   set up .venv, build the controller FMU, walk on flat ground (runs/walk/)
#   make test   set up .venv, run the default test suite
PY ?= python3
VENV := .venv
STAMP := $(VENV)/.installed

.PHONY: walk test bench clean

$(STAMP): pyproject.toml
	test -x $(VENV)/bin/python || $(PY) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -e ".[test,optimize]"
	touch $(STAMP)

walk: $(STAMP)
	$(VENV)/bin/reflexwalk walk

test: $(STAMP)
	$(VENV)/bin/python -m pytest -q

clean:
	rm -rf build runs
