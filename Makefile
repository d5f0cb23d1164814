# The two set-up commands (see README.md): `make demo` and `make test`. Both install what is
# missing (Debian packages, a virtual environment), build incrementally and then run.
PYTHON ?= python3
# VENV and BUILD_DIR may be overridden to keep parallel work trees' builds apart.
VENV ?= .venv
BUILD_DIR ?= build/{wheel_tag}
VPY := $(VENV)/bin/python
APT_PACKAGES := libopenmesh-dev libosd-dev libopenvdb-dev libcgal-dev libembree-dev libboost-iostreams-dev libtbb-dev libnanoflann-dev libeigen3-dev
# GoogleTest, for the C++ API tests in tests/cpp (built against the installed package by make test);
# Node.js and glslang-tools run the viewer's page script and check its shaders (tests/test_viewer.py).
TEST_APT_PACKAGES := libgtest-dev glslang-tools nodejs
# One CGAL translation unit needs ~2 GiB; two jobs keep the peak within a 2-core machine.
export CMAKE_BUILD_PARALLEL_LEVEL ?= 2
# ccache, where installed, lets parallel work trees under one parent share compiled objects.
ifneq ($(shell command -v ccache 2>/dev/null),)
export CMAKE_CXX_COMPILER_LAUNCHER ?= ccache
export CCACHE_BASEDIR ?= $(abspath $(CURDIR)/..)
export CCACHE_NOHASHDIR ?= 1
endif

.PHONY: demo stubs test test-quick bench bench-direct embree-direct build system-packages clean sanitize lint golden fuzz build-sanitized docs typecheck wheel wheel-test

demo: build
	$(VPY) examples/demo.py

# Rewrites the checked-in type stubs of the compiled modules (python/shapekit/_core/*.pyi, _cgal/*.pyi)
# from the build; tests/test_types.py fails while they are stale.
stubs: build
	$(VPY) packaging/generate_stubs.py

# Rewrites tests/data/golden from the current renderer: look at the pictures before committing.
golden: build
	$(VPY) tests/test_rendering.py --regenerate-golden

# Type checking first (make typecheck), then the suite on TEST_JOBS processes (pytest-xdist),
# then the timing-sensitive tests alone; the checked-mode pass leaves out the larger inputs and
# the tests checked mode cannot reach (see the markers in pyproject.toml). A test running past
# TEST_TIMEOUT seconds fails with every thread's stack (pytest-timeout) instead of holding up the
# run.
TEST_JOBS ?= 2
TEST_TIMEOUT ?= 900
PYTEST := $(VPY) -m pytest -q --timeout=$(TEST_TIMEOUT)
test: build typecheck
	@./.ci/install-system-packages $(TEST_APT_PACKAGES)
	$(PYTEST) -n $(TEST_JOBS) -m "not serial" tests
	$(PYTEST) -m serial tests
	SHAPEKIT_CHECK=1 $(PYTEST) -n $(TEST_JOBS) -m "not slow and not serial and not unchecked" tests
	$(VPY) benchmarks/run.py --quick

# Open3D's wheel needs libusb at import time. MeshLib (non-commercial licence) is a benchmark peer
# only, never a dependency of shapekit. The CSG property suite's long run (CSG_PAIRS random pairs)
# prints its counts after the tables.
CSG_PAIRS ?= 400
bench: build
	@./.ci/install-system-packages libusb-1.0-0 || echo "libusb missing: Open3D is skipped"
	$(VPY) -m pip install -q trimesh embreex open3d libigl pymeshlab manifold3d fast-simplification meshlib || echo "some benchmark peers could not be installed; they are skipped"
	$(MAKE) embree-direct || echo "benchmarks/embree_direct not built: the ray rows print no direct limit"
	$(VPY) benchmarks/run.py
	SHAPEKIT_CSG_PAIRS=$(CSG_PAIRS) $(VPY) -m pytest -q -s -p no:cacheprovider tests/test_csg_properties.py

# The libraries called directly from C++, no Python: the limits the Python calls are measured against.
SHARED_MESHES := ../shared/data/meshes
# Embree called from C++ on the rays the benchmarks trace (their rows print it as the limit).
embree-direct:
	cmake -S benchmarks/embree_direct -B build/embree_direct -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
	cmake --build build/embree_direct

bench-direct: embree-direct
	cmake -S benchmarks/osd_direct -B build/osd_direct -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
	cmake --build build/osd_direct
	build/embree_direct/embree_direct $(SHARED_MESHES)/armadillo.obj
	build/embree_direct/embree_direct torus
	build/osd_direct/osd_direct $(SHARED_MESHES)/spot_quadrangulated.obj catmull-clark 3
	build/osd_direct/osd_direct torus catmull-clark 3
	build/osd_direct/osd_direct $(SHARED_MESHES)/armadillo.obj loop 2

# The C++ core under AddressSanitizer + UndefinedBehaviorSanitizer (a separate build in
# SANITIZE_DIR): tests/sanitize/driver.cpp replays SANITIZE_DATA through every reader with
# SANITIZE_MUTATIONS corruptions per file and runs the core operations on what parses. The
# defaults are the bounded subset; SANITIZE_DATA="tests/data ../shared/data" is the full run.
SANITIZE_DIR ?= build/sanitize
SANITIZE_DATA ?= tests/data
SANITIZE_MUTATIONS ?= 300
sanitize: system-packages
	cmake -S tests/sanitize -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=Sanitize
	cmake --build $(SANITIZE_DIR)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
	UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	    $(SANITIZE_DIR)/sanitize_driver --mutations $(SANITIZE_MUTATIONS) $(SANITIZE_DATA)

# The property suite (tests/test_hostile.py) at length: FUZZ_EXAMPLES adversarial meshes instead
# of make test's 60, and every array layout; prints the inputs tried and each operation's outcomes.
# SANITIZE=1 runs it against the package built with AddressSanitizer and UndefinedBehaviorSanitizer
# (CMake's SHAPEKIT_SANITIZE, in its own build dir SANITIZE_BUILD_DIR, installed into
# SANITIZE_SITE, which PYTHONPATH puts before the virtual environment's copy) with the ASan runtime
# preloaded into the interpreter, libstdc++ with it (the interpreter does not link libstdc++, and
# ASan's __cxa_throw interceptor must find the real one when it starts): a sanitizer report ends
# the worker interpreter, and the test fails with the report and the input that caused it.
FUZZ_EXAMPLES ?= 3000
SANITIZE ?=
SANITIZE_BUILD_DIR ?= build/sanitize-python
SANITIZE_SITE ?= build/sanitize-site
SANITIZE_ENV = PYTHONPATH=$(abspath $(SANITIZE_SITE)) \
    LD_PRELOAD="$(shell $(CXX) -print-file-name=libasan.so) $(shell $(CXX) -print-file-name=libstdc++.so)" \
    PYTHONMALLOC=malloc ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 SHAPEKIT_FUZZ_SANITIZED=1
fuzz: $(if $(SANITIZE),build-sanitized,build)
	$(if $(SANITIZE),$(SANITIZE_ENV)) SHAPEKIT_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(VPY) -m pytest -q -s tests/test_hostile.py

# The package with ASan + UBSan for make fuzz SANITIZE=1 (never installed into the virtual environment).
build-sanitized: $(VENV)/.stamp system-packages
	$(VPY) -m pip install -q --no-build-isolation --no-deps --upgrade --target '$(SANITIZE_SITE)' \
	    --config-settings=build-dir='$(SANITIZE_BUILD_DIR)' --config-settings=cmake.define.SHAPEKIT_SANITIZE=ON .

system-packages:
	@./.ci/install-system-packages $(APT_PACKAGES)

$(VENV)/.stamp: pyproject.toml | system-packages
	$(PYTHON) -m venv --system-site-packages $(VENV)
	$(VPY) -m pip install -q --upgrade "scikit-build-core>=0.10" "pybind11>=2.12" "numpy>=1.23" \
	    "pytest>=7" "pytest-xdist>=3" "pytest-timeout>=2" "hypothesis>=6" "scipy>=1.9" "trimesh>=4" "rtree>=1" "scikit-image>=0.19" "manifold3d>=2" "geomdl>=5.3" \
	    "meshio>=5" "psutil>=5" "dask>=2023.1" "distributed>=2023.1" "pyarrow>=14" "tqdm>=4" \
	    "pillow>=9" "imageio-ffmpeg>=0.4" "pybind11-stubgen==3.0.0"
	touch $@

# pip runs every time; scikit-build-core's persistent build dir makes a no-change rebuild take seconds.
# SHAPEKIT_WERROR=ON (the default, as in CI) makes compiler warnings errors; every target that builds
# uses the same value, since a change of flags recompiles everything. Further CMake options go in
# CMAKE_ARGS.
SHAPEKIT_WERROR ?= ON
build: $(VENV)/.stamp system-packages
	$(VPY) -m pip install -q --no-build-isolation --no-deps --config-settings=build-dir='$(BUILD_DIR)' \
	    --config-settings=cmake.define.SHAPEKIT_WERROR=$(SHAPEKIT_WERROR) .

# Linters: ruff (lint and format check), codespell, mypy (types) and clang-format's check of the C++
# sources against .clang-format (Debian's clang-format). The Python tools are pinned because new
# releases add rules.
LINT_TOOLS := ruff==0.17.8 codespell==2.4.3 mypy==2.5.0
CPP_SOURCES = $(shell git ls-files '*.cpp' '*.hpp' '*.h')
$(VENV)/.lint-stamp: Makefile
	test -x $(VPY) || $(PYTHON) -m venv --system-site-packages $(VENV)
	$(VPY) -m pip install -q $(LINT_TOOLS) "numpy>=1.23"  # mypy reads numpy's annotations
	touch $@

lint: $(VENV)/.lint-stamp
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/codespell
	$(VPY) -m mypy
	@./.ci/install-system-packages clang-format
	clang-format --dry-run --Werror $(CPP_SOURCES)

# Type checking alone ([tool.mypy] in pyproject.toml: the package's annotations, python/shapekit).
typecheck: $(VENV)/.lint-stamp
	$(VPY) -m mypy

# The documentation site (mkdocs.yml, pages in docs/) into DOCS_SITE: the gallery's pictures made by
# its examples, the API pages from the installed package's docstrings, warnings as errors, then a
# check that no page loads anything from the network. The tools are pinned like the linters.
DOCS_SITE ?= build/site
DOCS_TOOLS := mkdocs==1.6.1 mkdocs-material==9.8.3 mkdocstrings==1.0.8 mkdocstrings-python==2.0.11 \
    griffelib==2.4.1 pymdown-extensions==14.0
$(VENV)/.docs-stamp: Makefile $(VENV)/.stamp
	$(VPY) -m pip install -q $(DOCS_TOOLS)
	touch $@

docs: build $(VENV)/.docs-stamp
	$(VPY) docs/gallery.py
	NO_MKDOCS_2_WARNING=1 $(VPY) -m mkdocs build --strict --site-dir $(DOCS_SITE)
	$(VPY) docs/check_offline.py $(DOCS_SITE)

# A self-contained wheel in WHEEL_DIR: the package built as `make build` builds it (same build dir, so
# nothing recompiles), then auditwheel copies the Debian libraries it links into the wheel, renames
# them and points the extensions' RPATHs at them; packaging/bundle_licences.py adds their Debian
# copyright files. `make wheel-test` installs that wheel into a fresh
# virtual environment without system site packages and runs tests/wheel/smoke.py there.
WHEEL_DIR ?= dist
WHEEL_PLATFORM ?= auto
WHEEL_VENV ?= build/wheel-venv
WHEEL_TOOLS := auditwheel==6.8.2 patchelf==0.19.3.0 wheel==0.48.0
wheel: build
	$(VPY) -m pip install -q $(WHEEL_TOOLS)
	rm -rf build/wheel-raw $(WHEEL_DIR)
	$(VPY) -m pip wheel -q --no-build-isolation --no-deps --config-settings=build-dir='$(BUILD_DIR)' \
	    --config-settings=cmake.define.SHAPEKIT_WERROR=$(SHAPEKIT_WERROR) -w build/wheel-raw .
	PATH="$(abspath $(VENV))/bin:$$PATH" $(VENV)/bin/auditwheel repair --strip --plat $(WHEEL_PLATFORM) \
	    -w $(WHEEL_DIR) build/wheel-raw/*.whl
	$(VPY) packaging/bundle_licences.py $(WHEEL_DIR)/*.whl

wheel-test: wheel
	rm -rf $(WHEEL_VENV)
	$(PYTHON) -m venv $(WHEEL_VENV)
	$(WHEEL_VENV)/bin/python -m pip install -q $(WHEEL_DIR)/*.whl "pytest>=7"
	cd $(WHEEL_VENV) && bin/python -m pytest -q -p no:cacheprovider --rootdir=. --confcutdir=. \
	    $(abspath tests/wheel/smoke.py)

clean:
	rm -rf build $(VENV)
