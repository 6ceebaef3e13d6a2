"""Ground-truth tests: references go to a cache of the test session's own, so that they
neither read nor litter the user's .lpv-cache; one cache for the whole session, so that a
reference that several modules use (cornell at 64x64, 2 x 512 spp) is rendered once."""

import pytest

# The quality gates' numbers were measured with this variant; another one (scalar_rgb, the
# fallback where LLVM 19 is missing) draws other samples and takes minutes at 1024 spp.
GATE_VARIANT = "llvm_ad_rgb"
# Quality gates: 64x64 images against references of 1024 spp in two halves of 512.
GATE_SIZE, GATE_SPP = 64, 1024


@pytest.fixture(scope="session", autouse=True)
def cache(tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        path = tmp_path_factory.mktemp("lpv-cache")
        mp.setenv("LPV_CACHE", str(path))
        yield path


@pytest.fixture(scope="session")
def gate_variant():
    """Skips a quality gate where Mitsuba's variant is not the one it was measured with."""
    from lpv.compare.mitsuba import choose_variant

    variant = choose_variant()
    if variant != GATE_VARIANT:
        pytest.skip(f"quality gates are measured with Mitsuba's {GATE_VARIANT}, not {variant}")
    return variant
