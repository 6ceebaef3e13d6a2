"""Per-pass times: GL timer queries on real GPUs, ctx.finish() and the wall clock on CPU
rasterisers (whose timer queries are wrong). A pass timed more than once in a frame (once
per cascade) reports the sum."""

from __future__ import annotations

import time

import moderngl


class PassTimer:
    def __init__(self, ctx: moderngl.Context, use_queries: bool):
        self.ctx = ctx
        self.use_queries = use_queries
        self._queries: dict[tuple, moderngl.Query] = {}  # (name, k-th use in a frame)
        self._wall: dict[str, float] = {}
        self._uses: dict[str, int] = {}  # in first-use order

    def start_frame(self):
        self._wall.clear()
        self._uses.clear()

    def __call__(self, name: str) -> _Span:
        """`with timer(name):` times the block. A small class rather than a generator-based
        context manager: the renderer opens about 20 of these a frame, and contextlib's
        machinery costs several times the timing itself in Python."""
        k = self._uses.get(name, 0)
        self._uses[name] = k + 1
        query = None
        if self.use_queries:
            query = self._queries.get((name, k))
            if query is None:
                query = self._queries[name, k] = self.ctx.query(time=True)
        return _Span(self, name, query)

    def results_ms(self) -> dict[str, float]:
        if self.use_queries:
            return {
                n: sum(self._queries[n, k].elapsed for k in range(uses)) / 1e6
                for n, uses in self._uses.items()
            }
        return {n: self._wall[n] * 1e3 for n in self._uses}

    @property
    def method(self) -> str:
        return "gl-timer-query" if self.use_queries else "finish+wall-clock"


class _Span:
    __slots__ = ("timer", "name", "query", "t0")

    def __init__(self, timer: PassTimer, name: str, query):
        self.timer, self.name, self.query = timer, name, query

    def __enter__(self):
        if self.query is not None:
            self.query.__enter__()
        else:
            self.timer.ctx.finish()
            self.t0 = time.perf_counter()

    def __exit__(self, *exc):
        if self.query is not None:
            self.query.__exit__(*exc)
        else:
            self.timer.ctx.finish()
            wall = self.timer._wall
            wall[self.name] = wall.get(self.name, 0.0) + time.perf_counter() - self.t0
        return False
