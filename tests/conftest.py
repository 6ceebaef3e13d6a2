"""Shared fixtures: one headless GL context for the session, checked for errors after
every test that used it, and renderers on it that no test changes; where the Mitsuba
references come from, and the variant their measured bounds hold for."""

import os

import pytest

from lpv.gpu.context import create_context

# What `renderer` and make_renderer() render at unless a test says otherwise.
BASE = {"width": 128, "height": 128}
# The bounds of the tests against Mitsuba were measured with this variant (benchmarks/
# README.md, "Quality gates and the export's agreement"); scalar_rgb, the fallback where
# LLVM 19 is missing, draws other samples and takes minutes at 1024 spp.
GATE_VARIANT = "llvm_ad_rgb"


@pytest.fixture(scope="session")
def ctx():
    context = create_context()
    yield context
    context.release()


@pytest.fixture(scope="session")
def make_renderer(ctx):
    """make_renderer(**overrides): a renderer on the session's context with Settings(128x128,
    **overrides). Tests that ask for the same settings share one renderer (its programs,
    meshes and volumes); it is the session's, so a test must not change it (settings or
    otherwise): a test that needs other settings asks for them here, and one that changes
    a renderer's settings to test that makes its own lpv.Renderer."""
    from lpv import Renderer, Settings

    made: dict = {}

    def make(**overrides) -> Renderer:
        settings = Settings(**{**BASE, **overrides})
        if settings not in made:
            made[settings] = Renderer(settings, ctx=ctx)
        return made[settings]

    make.made = made  # for the check after each test (_no_gl_error)
    yield make
    for r in made.values():
        r.release()


@pytest.fixture(scope="session")
def renderer(make_renderer):
    return make_renderer()


@pytest.fixture(scope="session")
def reference_cache(tmp_path_factory):
    """Where the session's Mitsuba references come from and go: $LPV_CACHE where it is set
    (`make test` sets it to ./.lpv-cache: a reference is path-traced once per key, which
    holds the scene, view, spp, seed, Mitsuba's version and variant), else a cache of the
    session's own, so that a bare pytest neither reads nor litters ./.lpv-cache."""
    given = os.environ.get("LPV_CACHE")
    path = given or str(tmp_path_factory.mktemp("lpv-cache"))
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("LPV_CACHE", path)
        yield path


@pytest.fixture(scope="session")
def gate_variant():
    """Pins Mitsuba's variant for the tests whose bounds were measured with it: they skip,
    saying why, where this machine's Mitsuba runs another one."""
    pytest.importorskip("mitsuba", reason="Mitsuba 3 is not installed")
    from lpv.compare.mitsuba import choose_variant

    variant = choose_variant()
    if variant != GATE_VARIANT:
        pytest.skip(
            f"bounds measured with Mitsuba's {GATE_VARIANT}, which does not run here (it "
            f"needs libLLVM 19: apt-get install libllvm19); {variant} draws other samples"
        )
    return variant


@pytest.fixture(autouse=True)
def _no_gl_error(request):
    # moderngl's calls go to the current context: a test that made (and released) a
    # renderer's own context left that one current, so the session's is entered again.
    if not any(n in request.fixturenames for n in ("ctx", "renderer", "make_renderer")):
        yield
        return
    context, shared = request.getfixturevalue("ctx"), request.getfixturevalue("make_renderer")
    context.__enter__()
    yield
    context.__enter__()
    assert context.error == "GL_NO_ERROR", f"GL error after {request.node.name}"
    changed = [s for s, r in shared.made.items() if r.settings != s]
    assert not changed, f"{request.node.name} changed the settings of a shared renderer"


def pytest_collection_modifyitems(items):
    """Test tiers (make test-fast leaves out slow, mitsuba and viewer): the ground-truth
    tests (tests/compare, and any test named for Mitsuba) path-trace; the viewer's open a
    window under Xvfb; the sweeps on a Ray runtime (test_sweep.py's ray_runtime) are slow:
    the runtime takes seconds to start, and each of its actors imports lpv and makes a
    context."""
    for item in items:
        path = item.path.as_posix()
        if "/tests/compare/" in path or "mitsuba" in item.name:
            item.add_marker(pytest.mark.mitsuba)
        if path.endswith("/test_viewer.py"):
            item.add_marker(pytest.mark.viewer)
        if "ray_runtime" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.slow)
