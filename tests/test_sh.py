"""SH identities by quadrature, and the propagation constants."""

import math

import numpy as np
import pytest

from lpv import sh


def _sphere(n: int, seed: int = 0):
    """Uniform random directions and the solid angle each one stands for."""
    w = np.random.default_rng(seed).normal(size=(n, 3))
    return w / np.linalg.norm(w, axis=1, keepdims=True), 4 * math.pi / n


def test_basis_is_orthonormal():
    w, dw = _sphere(400_000)
    y = sh.basis(w)
    gram = y.T @ y * dw
    np.testing.assert_allclose(gram, np.eye(4), atol=0.01)


def test_basis_signs_follow_condon_shortley():
    # Y1-1 = -c y, Y10 = c z, Y11 = -c x: check the sign of each at the axis it depends on.
    assert sh.basis(np.array([0.0, 1.0, 0.0]))[1] < 0
    assert sh.basis(np.array([0.0, 0.0, 1.0]))[2] > 0
    assert sh.basis(np.array([1.0, 0.0, 0.0]))[3] < 0


@pytest.mark.parametrize("n", [(0, 0, 1), (1, 0, 0), (0.3, -0.8, 0.52)])
def test_cosine_lobe_is_the_projection_of_the_clamped_cosine(n):
    n = np.asarray(n) / np.linalg.norm(n)
    w, dw = _sphere(400_000, seed=1)
    projected = (np.maximum(0.0, w @ n)[:, None] * sh.basis(w)).sum(0) * dw
    np.testing.assert_allclose(sh.cosine_lobe(n), projected, atol=0.01)
    # The zonal coefficients of REFERENCE.md.
    assert sh.cosine_lobe(np.array([0, 0, 1.0]))[0] == pytest.approx(0.886226925, abs=1e-8)
    assert sh.cosine_lobe(np.array([0, 0, 1.0]))[2] == pytest.approx(1.023326708, abs=1e-8)


@pytest.mark.parametrize("w", [(0, 0, 1), (0.3, -0.8, 0.52)])
def test_a_beam_carries_unit_flux_along_its_direction(w):
    """sh.beam is the projection of a delta: the function it stands for integrates to 1
    (the flux) and its first moment is w, exactly (the cosine lobe of unit flux, lobe / pi,
    has the same flux and 2/3 of that moment)."""
    w = np.asarray(w) / np.linalg.norm(w)
    d, dw = _sphere(400_000, seed=2)
    f = sh.basis(d) @ sh.beam(w)  # the beam's 2-band function
    assert (f * dw).sum() == pytest.approx(1.0, abs=0.01)
    np.testing.assert_allclose((f[:, None] * d).sum(0) * dw, w, atol=0.01)
    lobe = sh.basis(d) @ (sh.cosine_lobe(w) / math.pi)
    np.testing.assert_allclose((lobe[:, None] * d).sum(0) * dw, 2 / 3 * w, atol=0.01)


def test_face_solid_angles():
    assert sh.FRONT_SOLID_ANGLE == pytest.approx(0.4006696846, abs=1e-10)
    assert sh.SIDE_SOLID_ANGLE == pytest.approx(0.4234313544, abs=1e-10)
    total = sum(sa for _, faces in sh.propagation_faces() for sa, _ in faces)
    assert total == pytest.approx(4 * math.pi, abs=1e-12)


def test_side_face_solid_angle_by_quadrature():
    # Directions from the source centre (0,0,0) hitting the destination cell's +y side face,
    # the square y = 0.5, x in [0.5, 1.5], z in [-0.5, 0.5], for main direction +x.
    w, dw = _sphere(2_000_000, seed=2)
    t = 0.5 / np.where(w[:, 1] > 0, w[:, 1], np.inf)
    hit = w * t[:, None]
    inside = (hit[:, 0] > 0.5) & (hit[:, 0] < 1.5) & (np.abs(hit[:, 2]) < 0.5)
    assert inside.sum() * dw == pytest.approx(sh.SIDE_SOLID_ANGLE, rel=0.01)


def test_glsl_header_carries_the_same_numbers():
    text = sh.glsl_header()
    assert f"{sh.FRONT_SOLID_ANGLE:.9g}" in text
    assert f"{sh.SIDE_SOLID_ANGLE:.9g}" in text
    assert f"{-sh.Y1:.9g} * w.y" in text and f"{-sh.Y1:.9g} * w.x" in text
