"""Shared fixtures: one headless GL context for the session, checked for errors after
every test that used it, and renderers on it that no test changes."""

import pytest

from lpv.gpu.context import create_context

# What `renderer` and make_renderer() render at unless a test says otherwise.
BASE = {"width": 128, "height": 128}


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
