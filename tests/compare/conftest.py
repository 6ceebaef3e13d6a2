"""Ground-truth tests: references come from the session's reference cache (tests/conftest.py:
$LPV_CACHE, or one of the session's own), so that a reference that several modules use
(cornell at 64x64, 2 x 512 spp) is rendered once; the tests whose bounds were measured
take `gate_variant`, which pins Mitsuba's variant."""

import pytest


@pytest.fixture(scope="session", autouse=True)
def cache(reference_cache):
    return reference_cache
