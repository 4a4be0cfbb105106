# The README's two commands: `make demo` (the main job) and `make test` (the tests).
# Each creates .venv and installs the project into it first, so a fresh clone needs nothing else.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
# Headless by default: no window opens in tests or on CI.
HEADLESS := SDL_VIDEODRIVER=dummy SDL_AUDIODRIVER=dummy PYGAME_HIDE_SUPPORT_PROMPT=1
OUT    ?= runs/demo

.PHONY: demo test test-slow test-plain test-oldest test-ecosystem test-docs lint typecheck docs bench clean

$(STAMP): pyproject.toml Makefile
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,hv,media,fast,bench,video,ray,docs]"
	# MOMAland's api_test checks the multi-agent envs; --no-deps because MOMAland 0.2 asks for both
	# pygame and (through pettingzoo[butterfly,sisl]) pygame-ce, two distributions writing one pygame/
	# folder, and pulls wandb, Box2D and more, none of which its api_test needs.
	$(BIN)/python -m pip install --quiet --no-deps "momaland>=0.2"
	touch $(STAMP)

demo: $(STAMP)
	$(HEADLESS) $(BIN)/python -m mo_lcs_envs.demo --out $(OUT)

test: $(STAMP)
	$(HEADLESS) $(BIN)/python -m pytest -q

test-slow: $(STAMP)
	$(HEADLESS) $(BIN)/python -m pytest -q -m slow

# A plain install: the wheel alone (no extras, so no numba) plus pytest to run the smoke suite, which
# compares each agent's learning curve with the compiled path of the project's venv. pytest runs from
# tests/ so that the installed wheel, not the source tree, is imported.
PLAIN := $(CURDIR)/.venv-plain
test-plain: $(STAMP)
	rm -rf $(PLAIN) build/plain-wheel
	$(PYTHON) -m venv $(PLAIN)
	$(PLAIN)/bin/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip wheel --quiet --no-deps -w build/plain-wheel .
	$(PLAIN)/bin/python -m pip install --quiet build/plain-wheel/*.whl pytest
	cd tests && $(HEADLESS) MO_LCS_PLAIN=1 MO_LCS_REFERENCE_PYTHON=$(CURDIR)/$(BIN)/python \
		$(PLAIN)/bin/python -m pytest -q -p no:cacheprovider -c ../pyproject.toml test_plain_install.py

# The oldest releases the project declares: every core dependency pinned to its lower bound
# (.ci/oldest_constraints.py reads them from pyproject.toml), then the whole fast suite. The two
# picture checks are left out: the committed pictures are drawn by the newest pygame-ce, and its text
# rendering differs from release to release.
OLDEST := $(CURDIR)/.venv-oldest
test-oldest:
	rm -rf $(OLDEST)
	$(PYTHON) -m venv $(OLDEST)
	$(OLDEST)/bin/python -m pip install --quiet --upgrade pip
	mkdir -p build
	$(PYTHON) .ci/oldest_constraints.py > build/oldest-constraints.txt
	$(OLDEST)/bin/python -m pip install --quiet -c build/oldest-constraints.txt -e ".[test]"
	$(OLDEST)/bin/python -m pip check
	$(HEADLESS) $(OLDEST)/bin/python -m pytest -q -p no:cacheprovider \
		--deselect tests/test_docs.py::test_generated_docs_are_up_to_date \
		--deselect tests/test_marl_docs.py::test_pictures_are_what_the_page_code_draws

# Installing into the venvs MORL users have: the newest Farama stack, and the same with torch's CPU
# wheel and morl-baselines; nothing may be downgraded and no pygame added. The second venv then runs the
# morl-baselines adapter tests.
test-ecosystem: $(STAMP)
	$(HEADLESS) $(BIN)/python -m pytest -q -p no:cacheprovider -m ecosystem tests/test_ecosystem.py

$(VENV)/.dev-stamp: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	touch $@

lint: $(VENV)/.dev-stamp
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: $(VENV)/.dev-stamp
	$(BIN)/pyright

# The site: the env pages from the docstrings (docs/generate.py), then Sphinx, warnings as errors.
docs: $(STAMP)
	$(HEADLESS) $(BIN)/python docs/generate.py
	$(HEADLESS) $(BIN)/python -m sphinx -W --keep-going -q -b html docs docs/_build/html

# A real browser on the built site: headless Chromium (Debian's, installed when missing) loads the
# landing page and an env page from file://, saves screenshots under docs/_build/screenshots and fails
# on any image that did not load.
test-docs: docs
	command -v chromium >/dev/null && command -v chromedriver >/dev/null || \
		(apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null)
	$(BIN)/python .ci/browser_check.py docs/_build/html docs/_build/screenshots

bench: $(STAMP)
	$(HEADLESS) $(BIN)/python benchmarks/bench_gridworld.py

clean:
	rm -rf $(VENV) $(PLAIN) $(OLDEST) runs .pytest_cache .hypothesis build dist docs/_build
