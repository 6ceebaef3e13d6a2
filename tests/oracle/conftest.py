"""The GPU passes against an oracle: the numpy reference (lpv.reference), which mirrors them
pass by pass, or a closed form (test_lights.py). The passes run one by one on inputs made
here, through the session's context."""

import pytest

from lpv.gpu.programs import Programs


@pytest.fixture(scope="session")
def programs(ctx):
    """The shader programs, compiled once for every oracle test."""
    programs = Programs(ctx)
    yield programs
    programs.release()
