"""Shared fixtures: one headless GL context for the session, checked for errors after
every test that used it."""

import pytest

from lpv.gpu.context import create_context


@pytest.fixture(scope="session")
def ctx():
    context = create_context()
    yield context
    context.release()


@pytest.fixture(autouse=True)
def _no_gl_error(request):
    # moderngl's calls go to the current context: a test that made (and released) a
    # renderer's own context left that one current, so the session's is entered again.
    uses_gl = "ctx" in request.fixturenames or "renderer" in request.fixturenames
    if uses_gl:
        request.getfixturevalue("ctx").__enter__()
    yield
    if uses_gl:
        context = request.getfixturevalue("ctx")
        context.__enter__()
        assert context.error == "GL_NO_ERROR", f"GL error after {request.node.name}"


@pytest.fixture(scope="session")
def renderer(ctx):
    from lpv import Renderer, Settings

    return Renderer(Settings(width=128, height=128), ctx=ctx)


def pytest_collection_modifyitems(items):
    """Test tiers (make test-fast leaves out slow, mitsuba and viewer): the ground-truth
    tests (tests/compare, and any test named for Mitsuba) path-trace; the viewer's open a
    window under Xvfb."""
    for item in items:
        path = item.path.as_posix()
        if "/tests/compare/" in path or "mitsuba" in item.name:
            item.add_marker(pytest.mark.mitsuba)
        if path.endswith("/test_viewer.py"):
            item.add_marker(pytest.mark.viewer)
