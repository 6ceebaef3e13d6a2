"""Renderers free what they make: every GL object, and the context when they made it."""

import dataclasses
import gc
import weakref

import moderngl
import pytest

from lpv import Renderer, Settings
from lpv.scene import load_scene

TINY = Settings(width=32, height=32, grid=8, rsm=32, shadow_map=64)


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


def _fresh_renderers(count: int) -> float:
    """RSS growth [MB] over `count` renderers made, used for a frame and released, after
    ten of the same to warm the allocators and the driver's caches."""
    scene = load_scene("cornell")
    for _ in range(10):
        with Renderer(TINY) as r:
            r.render(scene)
    gc.collect()
    before = _rss_mb()
    for i in range(count):
        if i % 2:
            with Renderer(TINY) as r:
                r.render(scene)
        else:
            r = Renderer(TINY)
            r.render(scene)
            r.release()
    gc.collect()
    return _rss_mb() - before


@pytest.mark.slow  # 4-7 s: make test-fast leaves it out
def test_forty_fresh_renderers_add_under_4_mb():
    # 20 MB for 200 renderers, proportionally (before: about 7 MB per renderer, its context).
    grown = _fresh_renderers(40)
    assert grown < 4.0, f"40 renderers added {grown:.1f} MB"


@pytest.mark.slow
def test_two_hundred_fresh_renderers_add_under_20_mb():
    grown = _fresh_renderers(200)
    assert grown < 20.0, f"200 renderers added {grown:.1f} MB"


def test_release_frees_every_object_and_the_own_context():
    scene = load_scene("cornell")
    r = Renderer(TINY)
    r.render(scene)
    assert sum(r.live_objects().values()) > 20
    raw = r.ctx.raw
    r.release()
    assert r.live_objects() == {}
    assert isinstance(raw.mglo, moderngl.InvalidObject)  # the context it made is gone
    r.release()  # a second call does nothing
    with pytest.raises(RuntimeError, match="released"):
        r.render(scene)


def test_a_callers_context_survives_and_its_own_objects_too(ctx):
    mine = ctx.buffer(reserve=16)
    with Renderer(TINY, ctx=ctx) as r:
        r.render(load_scene("cornell"))
        assert sum(r.live_objects().values()) > 20
    assert r.live_objects() == {}
    assert not isinstance(ctx.mglo, moderngl.InvalidObject)
    assert not isinstance(mine.mglo, moderngl.InvalidObject)
    mine.release()
    # The context still renders.
    with Renderer(TINY, ctx=ctx) as again:
        assert again.render(load_scene("cornell")).image.max() > 0
    assert ctx.error == "GL_NO_ERROR"


def test_a_scene_that_outlives_its_renderers_keeps_none_of_them_alive():
    """gpu/meshes.py's finalizers on the scene's meshes and materials held the renderer's
    buffers, and through them its context, for as long as the scene lived."""
    scene = load_scene("sunroom")
    refs = []
    for _ in range(3):
        r = Renderer(TINY)
        r.render(scene)
        refs.append((weakref.ref(r), r.ctx.raw))
        del r  # dropped without release()
    gc.collect()
    assert all(ref() is None for ref, _ in refs)
    # A dropped renderer's objects and context are freed at the next safe point: here the
    # next renderer's creation. The scene still renders, uploaded anew.
    with Renderer(TINY) as r:
        assert all(isinstance(raw.mglo, moderngl.InvalidObject) for _, raw in refs)
        assert r.render(scene).image.max() > 0


def test_another_renderer_keeps_working_when_one_is_released():
    scene = load_scene("cornell")
    with Renderer(TINY) as a:
        first = a.render(scene).image
        with Renderer(TINY) as b:
            b.render(scene)
        again = a.render(scene).image
    assert (first == again).all()


def test_gl_objects_stay_flat_over_frames_with_settings_changes(ctx):
    """Live objects counted by the renderer's tracking context, and objects dropped without
    release() caught by moderngl's context_gc mode. (A probe texture's GL name grows on Mesa
    with every object made and deleted, leak or not: Mesa does not reuse GL names.)"""
    scene = load_scene("glossy")
    edits = [
        {},
        {"grid": 12},
        {"width": 48},
        {"gi": "none"},
        {"occlusion": False},
        {"gi": "rsm-gather"},
        {"gi": "gathered"},
        {"gi": "gathered", "cascades": 0},
        {"bounces": 2, "gi": "lpv"},
        {"cascades": 0},
        {"shadow_map": 32},
    ]
    ctx.gc_mode = "context_gc"
    counts = []
    try:
        with Renderer(TINY, ctx=ctx) as r:
            for frame in range(3 * 2 * len(edits)):  # three cycles of two frames per edit
                r.settings = dataclasses.replace(TINY, **edits[(frame // 2) % len(edits)])
                r.render(scene, image=False, aovs=())
                if frame % 2:
                    counts.append(sum(r.live_objects().values()))
            gc.collect()
            dropped = [o for o in ctx.objects if not isinstance(o, moderngl.InvalidObject)]
    finally:
        ctx.gc_mode = None
        ctx.objects.clear()
    # The first cycle compiles the program variants; the second and third hold the same.
    n = len(edits)
    assert counts[n : 2 * n] == counts[2 * n :], counts
    assert max(counts) > 40 and not dropped, (counts, len(dropped))


def test_a_renderer_on_a_callers_context_after_one_was_dropped(ctx):
    """The dropped renderer's context, released when the next renderer is made, was left
    current: the next one's objects went to it (GL_INVALID_OPERATION in its first frame)."""
    scene = load_scene("cornell")
    Renderer(TINY).render(scene)  # dropped without release()
    gc.collect()
    with Renderer(TINY, ctx=ctx) as r:
        assert r.render(scene).image.max() > 0
    assert ctx.error == "GL_NO_ERROR"
