# make demo: set up .venv (and missing Debian packages when root), render the built-in scenes.
# make test: the whole test suite. make test-fast: without the slow, Mitsuba and viewer tests.
# make lint: ruff. make fuzz: atheris on the loaders.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.lpv-installed
# The viewer and its tests: a virtual X server (xvfb-run needs xauth, only a Recommends of
# xvfb), GLX, and the X libraries that the glfw wheel's libglfw.so loads at run time.
VIEWER_PACKAGES := xvfb xauth libglx-mesa0 libx11-6 libx11-xcb1 libxext6 libxrender1 libxrandr2 \
	libxinerama1 libxcursor1 libxi6 libxxf86vm1
SYSTEM_PACKAGES := libegl1 libegl-mesa0 libgl1-mesa-dri $(VIEWER_PACKAGES)
OPTIONAL_PACKAGES := libllvm19

.PHONY: demo test test-fast lint bench fuzz setup system-deps clean

demo: setup
	$(BIN)/lpv render cornell -o out/cornell.png --aovs out/cornell
	$(BIN)/lpv render sunroom -o out/sunroom.png --aovs out/sunroom
	$(BIN)/lpv render tests/data/BoxTextured/BoxTextured.gltf -o out/box.png

# The Mitsuba references of make test come from (and go to) ./.lpv-cache unless LPV_CACHE
# names another cache: a second run path-traces nothing (tests/conftest.py, reference_cache).
test: setup
	LPV_CACHE="$${LPV_CACHE:-$(CURDIR)/.lpv-cache}" $(BIN)/python -m pytest -q

test-fast: setup
	$(BIN)/python -m pytest -q -m "not slow and not mitsuba and not viewer"

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

# Coverage-guided fuzzing of the scene loaders (atheris), 60 s by default:
# make fuzz FUZZ_ARGS="-max_total_time=600". Needs the fuzz extra (atheris).
fuzz: setup
	@$(BIN)/python -c 'import atheris' 2>/dev/null || $(BIN)/python -m pip install -q -e '.[fuzz]' \
		|| { echo "make fuzz: atheris does not install on this Python; the seeded fuzz tests (tests/test_fuzz.py) still run in make test" >&2; exit 1; }
	$(BIN)/python tools/fuzz_loaders.py -max_total_time=60 $(FUZZ_ARGS)

bench: setup
	$(BIN)/python benchmarks/run_core.py

setup: system-deps $(STAMP)

system-deps:
	@tools/system-deps.sh $(SYSTEM_PACKAGES) --optional $(OPTIONAL_PACKAGES)

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 10) else "lpv needs Python 3.10 or newer")'
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q -e '.[test,viewer,cluster]'
	touch $@

clean:
	rm -rf $(VENV) out .pytest_cache
