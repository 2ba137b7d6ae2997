# Two commands do all set-up on a fresh machine (see README.md):
#   make run    create .venv, install, run the paper's T-maze experiment (headless, default config)
#   make test   create .venv, install with the test extra, run the test suite
#   make mutation   mutmut on a fixed sample of the model core's, perception's and the
#                   controllers' mutants, then the table per package (docs/mutation.md)
PYTHON ?= python3
VENV ?= .venv
export OPENBLAS_NUM_THREADS ?= 1
export LP_NUM_THREADS ?= 0
export MUJOCO_GL ?= egl

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -e '.[test]'
	touch $@

.PHONY: install run test mutation
install: $(VENV)/.installed

run: $(VENV)/.installed
	$(VENV)/bin/tamwg run --out runs/paper --force

# pytest exits 5 when it collected no test: say so and do not fail on it.
test: $(VENV)/.installed
	@$(VENV)/bin/python -m pytest -q; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "no tests collected"; exit 0; fi; exit $$rc

# One mutant in MUTATION_EVERY, chosen by its name; MUTATION_EVERY=1 runs all (hours on one core).
MUTATION_EVERY ?= 20
$(VENV)/.mutation-installed: $(VENV)/.installed
	$(VENV)/bin/pip install --quiet -e '.[test,mutation]'
	touch $@

mutation: $(VENV)/.mutation-installed
	$(VENV)/bin/python tests/mutation/mutmut_sample.py run --every $(MUTATION_EVERY)
	$(VENV)/bin/python tests/mutation/mutmut_sample.py report --every $(MUTATION_EVERY)
