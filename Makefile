# texlab: `make run` opens the window (or, without a display, renders the gallery), `make test`
# runs the test suite. Both create the virtual environment in .venv on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: setup run test lint docs assets compare bench soak mutants fingerprint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

setup: $(STAMP)

run: $(STAMP)
	$(BIN)/texlab run

# pyproject.toml's addopts: -ra, and one pytest-xdist worker per CPU (-n auto).
test: $(STAMP)
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check app tests
	$(BIN)/lint-imports --no-cache

# The performance figures (several minutes; README.md's table is its --markdown output).
bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[bench]'
	$(BIN)/texlab bench

# 2,000 headless switches across every technique and state: GL objects and RSS afterwards.
soak: $(STAMP)
	$(BIN)/texlab bench --only soak

# The README's pictures: the gallery, and a few GPU | CPU | diff cases of the comparison.
docs: $(STAMP)
	$(BIN)/python docs/architecture.py
	$(BIN)/texlab gallery -o docs/gallery --size 640x400 --force
	$(BIN)/texlab shot --technique texture-mapping --size 960x600 -o docs/texture-mapping.png --force
	$(BIN)/texlab shot --technique magnification --set filter=LINEAR --split filter=NEAREST \
	    --size 480x300 -o docs/magnification-split.png --force
	$(BIN)/texlab shot --technique minification --set filter=LINEAR_MIPMAP_LINEAR \
	    --split filter=NEAREST --size 480x300 -o docs/minification-split.png --force
	$(BIN)/texlab shot --technique minification --set filter=LINEAR_MIPMAP_LINEAR \
	    --split filter=NEAREST --size 280x176 --frames 16 --fps 8 -o docs/minification.gif --force
	$(BIN)/texlab shot --technique bump-mapping --set surface=torus --split method=off \
	    --size 480x300 -o docs/bump-split.png --force
	mkdir -p docs/bump
	for method in bump normal-map parallax occlusion; do \
	    $(BIN)/texlab shot --technique bump-mapping --set surface=quad --set light=low \
	        --set method=$$method --size 480x400 -o docs/bump/$$method.png --force || exit 1; done
	$(BIN)/texlab normalmap assets/photos/brick-wall.png --invert -o docs/bump/brick-wall-normals.png \
	    --cavity docs/bump/brick-wall-cavity.png --preview docs/bump/brick-wall-preview.png \
	    --preview-size 360x300 --force
	$(BIN)/texlab normalmap assets/photos/gravel.png -o docs/bump/gravel-normals.png \
	    --preview docs/bump/gravel-preview.png --preview-size 360x300 --force
	$(BIN)/texlab compare --technique texture-mapping --size 240x150 --html docs/compare --force \
	    --set texture=checker --set wrap=REPEAT --set scale=1 --set env=MODULATE --set view=scene
	$(BIN)/texlab compare --technique minification --size 240x150 --html docs/conformance --force \
	    --set scene=ground --set filter=LINEAR_MIPMAP_NEAREST --set anisotropy=1 --set lod_bias=0 \
	    --set mips=hardware

# The shipped textures, regenerated from app/imaging/procedural.py, and the room's
# lightmaps, baked again.
assets: $(STAMP)
	$(BIN)/python -m app.imaging.assets
	$(BIN)/python -m app.tools.models
	$(BIN)/texlab bake -o assets/lightmaps --force

# Every technique and state, GPU against the CPU reference, as a report page.
compare: $(STAMP)
	$(BIN)/texlab compare --all --html compare-report --force

# Real bug classes injected into the shaders and sampler set-up: the comparison must catch
# each (README.md's kill-rate table is this output).
mutants: $(STAMP)
	$(BIN)/texlab mutants

# The driver cards in docs/drivers/: this machine's llvmpipe and softpipe, measured.
fingerprint: $(STAMP)
	$(BIN)/texlab fingerprint -o docs/drivers --force
	GALLIUM_DRIVER=softpipe $(BIN)/texlab fingerprint -o docs/drivers --force

clean:
	rm -rf $(VENV) test-artifacts compare-report .pytest_cache
