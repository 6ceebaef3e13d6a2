"""The renderer's resource holder (gpu/resources.py), without GL: made once per key, the old
one released before its replacement is made, a driver's refusal as one InputError."""

import moderngl
import pytest

from lpv.errors import InputError
from lpv.gpu.resources import Resources


class _Made:
    def __init__(self, log, name):
        self.log, self.name = log, name

    def release(self):
        self.log.append(("released", self.name))


class _Parking:
    def __init__(self, log):
        self.log = log

    def use(self):
        self.log.append(("parked",))


def test_made_once_per_key_and_remade_when_it_changes():
    log = []
    made = Resources(_Parking(log))
    first = made.get("gbuffer", (64, 48), lambda: _Made(log, "a"))
    assert made.get("gbuffer", (64, 48), lambda: _Made(log, "b")) is first
    assert made.gbuffer is first and "gbuffer" in made and made.shade is None
    second = made.get("gbuffer", (32, 32), lambda: (log.append(("make",)), _Made(log, "c"))[1])
    assert second is not first and made.gbuffer is second
    # The framebuffer is parked and the old one released before the new one is made.
    assert log == [("parked",), ("released", "a"), ("make",)]
    made.forget()
    assert made.gbuffer is None and "gbuffer" not in made


def test_a_drivers_refusal_is_one_input_error_naming_the_resource():
    made = Resources(_Parking([]))
    made.get("volumes", (32, 4), lambda: _Made([], "old"))

    def refuse():
        raise moderngl.Error("GL_OUT_OF_MEMORY\nmore detail")

    with pytest.raises(InputError, match=r"could not allocate the volumes .*GL_OUT_OF_MEMORY\)"):
        made.get("volumes", (256, 4), refuse)
    assert made.propagation_volumes is None  # the old one was released, nothing half-made
