"""The shared fixtures of tests/conftest.py: make_renderer gives one renderer per settings,
all on the session's context, and `renderer` is its default one."""

import lpv


def test_make_renderer_keeps_one_renderer_per_settings_on_the_sessions_context(
    make_renderer, renderer, ctx
):
    coarse = make_renderer(grid=8)
    assert make_renderer(grid=8) is coarse and coarse is not renderer
    assert coarse.settings == lpv.Settings(width=128, height=128, grid=8)
    assert make_renderer() is renderer and renderer.settings == lpv.Settings(width=128, height=128)
    assert coarse.ctx.raw is ctx and renderer.ctx.raw is ctx
