# The README's two commands: `make demo` (the main job) and `make test` (the tests).
# Each creates .venv and installs the project into it first, so a fresh clone needs nothing else.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
# Headless by default: no window opens in tests or on CI.
HEADLESS := SDL_VIDEODRIVER=dummy SDL_AUDIODRIVER=dummy PYGAME_HIDE_SUPPORT_PROMPT=1
OUT    ?= runs/demo

.PHONY: demo test test-slow lint typecheck docs bench clean

$(STAMP): pyproject.toml Makefile
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,hv,media,fast,bench,video,ray]"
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

$(VENV)/.dev-stamp: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	touch $@

lint: $(VENV)/.dev-stamp
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: $(VENV)/.dev-stamp
	$(BIN)/pyright

docs: $(STAMP)
	$(HEADLESS) $(BIN)/python docs/generate.py

bench: $(STAMP)
	$(HEADLESS) $(BIN)/python benchmarks/bench_gridworld.py

clean:
	rm -rf $(VENV) runs .pytest_cache .hypothesis build dist
