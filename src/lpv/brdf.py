"""The microfacet BRDF of glossy materials, in numpy: the one source of truth for
brdf.glsl's functions and for the table it samples.

Our BRDF of a material with base colour a, roughness r and metallic m (glTF's
metallic-roughness model, as Mitsuba 3 evaluates its pieces):
  GGX normal distribution with alpha = r^2 (as glTF defines it), at least ALPHA_MIN;
  Smith's separable shadowing-masking G = G1(v) G1(l) (Mitsuba's `distr.G`);
  Schlick's Fresnel F(c) = F0 + (1 - F0)(1 - c)^5 of the half-vector angle;
  specular f_s(F0) = F D G / (4 cos_v cos_l);
  dielectric (metallic 0): f_s(0.04) + a/pi * t(cos_v) t(cos_l) / (eta^2 (1 - R_int)),
    Mitsuba's `roughplastic` with eta = 1.5: the diffuse base is seen through the coat,
    t(mu) = 1 - E(mu) is the light the coat lets through (E its directional albedo) and
    1 / (1 - R_int) sums the light that the coat reflects back down, again and again;
  conductor (metallic 1): f_s(a);
  metallic between: (1 - m) dielectric + m conductor (Mitsuba's `blendbsdf`).
The material with r = 1 and m = 0 is not this BRDF but the plain Lambertian a/pi, as it
was before glossy materials (Material.diffuse).

Where Mitsuba differs (compare/mitsuba.py exports roughplastic and roughconductor):
- Fresnel: Mitsuba uses the exact dielectric Fresnel of eta 1.5 (plastic), which Schlick's
  approximation misses by at most 0.036 in reflectance (measured in tests/test_glossy.py),
  and the exact conductor Fresnel of a complex index (eta, k) (conductor): the export
  picks, per channel, the (eta, k) whose normal-incidence reflectance is F0 and whose
  curve is closest to Schlick's (conductor_ior; within 0.03, 0.004 for F0 >= 0.6). The
  plain choice k = 0, eta = (1 + sqrt F0) / (1 - sqrt F0) would miss it by up to 0.5 at
  grazing angles (its Brewster dip).
- The plastic's t and R_int: Mitsuba tabulates them for its exact Fresnel; ours take E
  from the Schlick table below, and R_int (light inside the coat, with total internal
  reflection, which Schlick cannot express) from the exact Fresnel of eta 1 / 1.5, summed
  over mu as Mitsuba sums it. R_int agrees with the value implied by Mitsuba's roughplastic
  eval (diffuse part at normal incidence) within 0.001 at roughness 0.3, but Mitsuba's is
  lower for rougher coats (0.352 vs our 0.374 at roughness 0.6, 0.020 vs 0.164 at 0.9),
  so there our plastic's diffuse part is 4% (0.6) to 20% (0.9) brighter than Mitsuba's.
  Measured against Mitsuba's BSDF eval in tests/test_glossy.py.

The table (split_sum_table) is the "split-sum" factorisation of the specular integral
(Karis 2013): for a radiance L that varies slowly over the lobe,
  int f_s(F0) L cos_l dl ~= L(reflection direction) * (F0 A(mu, r) + B(mu, r)),
  A = int (1 - (1 - v.h)^5) f_s(1)/F cos_l dl,  B = int (1 - v.h)^5 f_s(1)/F cos_l dl,
with mu = cos_v. We compute A and B by deterministic quadrature (stratified samples of
the GGX half-vector distribution), so no published fit is involved.
"""

from __future__ import annotations

import functools

import numpy as np

IOR = 1.5  # the dielectric's index of refraction (glTF's F0 = 0.04)
F0_DIELECTRIC = ((IOR - 1) / (IOR + 1)) ** 2  # 0.04
ALPHA_MIN = 2e-3  # GGX alpha floor: a perfect mirror (alpha 0) is a delta lobe
TABLE_SIZE = 32  # the table's samples of mu = cos_v and of roughness, each from 0 to 1
SAMPLES = 48  # per axis of the stratified half-vector quadrature (48^2 per entry)
INTERNAL_MU_SAMPLES = 64  # R_int's sum over mu, as Mitsuba's (MI_ROUGH_TRANSMITTANCE_RES)


def alpha(roughness):
    return np.maximum(np.asarray(roughness, np.float64) ** 2, ALPHA_MIN)


def ggx_d(cos_h, a):
    """GGX normal distribution [1/sr] of a half vector at cos_h from the normal."""
    a2 = a * a
    d = cos_h * cos_h * (a2 - 1.0) + 1.0
    return a2 / (np.pi * d * d)


def smith_g1(cos_w, a):
    """Smith's masking of the direction at cos_w from the normal, for GGX."""
    c2 = np.clip(cos_w * cos_w, 1e-12, 1.0)
    tan2 = (1.0 - c2) / c2
    return 2.0 / (1.0 + np.sqrt(1.0 + a * a * tan2))


def schlick(f0, cos_d):
    return f0 + (1.0 - f0) * (1.0 - cos_d) ** 5


def fresnel_dielectric(cos_i, eta):
    """Exact unpolarised Fresnel reflectance at a dielectric interface, light arriving at
    cos_i from the side where the relative index (other side over this) is eta."""
    cos_i = np.clip(np.asarray(cos_i, np.float64), 0.0, 1.0)
    sin_t2 = (1.0 - cos_i**2) / eta**2
    cos_t = np.sqrt(np.clip(1.0 - sin_t2, 0.0, 1.0))
    rs = (cos_i - eta * cos_t) / np.maximum(cos_i + eta * cos_t, 1e-12)
    rp = (eta * cos_i - cos_t) / np.maximum(eta * cos_i + cos_t, 1e-12)
    return np.where(sin_t2 >= 1.0, 1.0, 0.5 * (rs * rs + rp * rp))


def fresnel_conductor(cos_i, eta, k):
    """Exact unpolarised Fresnel reflectance of a conductor of complex index eta + i k,
    light arriving from vacuum at cos_i (arrays broadcast)."""
    c = np.clip(np.asarray(cos_i, np.float64), 0.0, 1.0)
    m = np.asarray(eta, np.float64) + 1j * np.asarray(k, np.float64)
    cos_t = np.sqrt(1.0 - (1.0 - c * c) / (m * m))
    rs = (c - m * cos_t) / (c + m * cos_t)
    rp = (m * c - cos_t) / (m * c + cos_t)
    return 0.5 * (np.abs(rs) ** 2 + np.abs(rp) ** 2)


def conductor_ior(f0) -> tuple[np.ndarray, np.ndarray]:
    """Per channel of F0 (capped at 0.999): the complex index (eta, k) whose reflectance
    at normal incidence, ((eta - 1)^2 + k^2) / ((eta + 1)^2 + k^2), is F0 and whose exact
    Fresnel curve is closest to Schlick's in the largest difference over all angles:
    eta from a grid, k from the normal-incidence equation."""
    f0 = np.minimum(np.asarray(f0, np.float64).reshape(-1, 1, 1), 0.999)
    eta = np.linspace(0.01, 4.0, 400).reshape(1, -1, 1)
    k2 = (f0 * (eta + 1) ** 2 - (eta - 1) ** 2) / (1.0 - f0)
    cos = np.linspace(0.0, 1.0, 101).reshape(1, 1, -1)
    k = np.sqrt(np.maximum(k2, 0.0))
    err = np.abs(fresnel_conductor(cos, eta, k) - schlick(f0, cos)).max(axis=-1)
    err = np.where(k2[..., 0] >= 0, err, np.inf)
    best = np.argmin(err, axis=1)
    rows = np.arange(len(best))
    return eta[0, best, 0], k[rows, best, 0]


def _half_vectors(a):
    """Stratified GGX half vectors (S^2, 3) about +z, distributed as D(h) cos_h."""
    u = (np.arange(SAMPLES) + 0.5) / SAMPLES
    u1, u2 = (x.ravel() for x in np.meshgrid(u, u, indexing="ij"))
    cos2 = (1.0 - u1) / (1.0 + (a * a - 1.0) * u1)
    cos_h, sin_h = np.sqrt(cos2), np.sqrt(1.0 - cos2)
    phi = 2.0 * np.pi * u2
    return np.stack([sin_h * np.cos(phi), sin_h * np.sin(phi), cos_h], axis=-1)


def _reflectance_weights(mu, a):
    """For view cos mu: per half-vector sample, v.h and f_s/F cos_l / pdf(l), whose mean
    over the samples times F is the directional albedo of the specular lobe."""
    mu = max(mu, 1e-4)
    v = np.array([np.sqrt(1.0 - mu * mu), 0.0, mu])
    h = _half_vectors(a)
    vh = h @ v
    l_z = 2.0 * vh * h[:, 2] - v[2]
    ok = (vh > 0) & (l_z > 0)
    # D G / (4 mu cos_l) * cos_l, over the pdf of l, D cos_h / (4 v.h).
    w = smith_g1(mu, a) * smith_g1(np.where(ok, l_z, 1.0), a) * vh / (mu * h[:, 2])
    return np.where(ok, vh, 0.0), np.where(ok, w, 0.0)


def mu_samples():
    """The table's cos_v values (as Mitsuba's roughplastic tabulates them: i / (N - 1))."""
    return np.linspace(0.0, 1.0, TABLE_SIZE)


@functools.lru_cache(maxsize=1)
def split_sum_table() -> np.ndarray:
    """(TABLE_SIZE roughness, TABLE_SIZE mu, 4) float32: A, B (above), R_int and E_mean.

    R_int(r): the coat's reflectance from inside for light spread evenly over the
    hemisphere (cosine-weighted), with the exact Fresnel of eta 1 / IOR, as Mitsuba's
    roughplastic defines m_internal_reflectance. E_mean(r) = 2 int E(mu) mu dmu, the coat's
    albedo (F0 0.04) for such light: what indirect light from all sides loses to it.
    Both depend on roughness only and are repeated along mu."""
    mus = mu_samples()
    inner_mus = np.linspace(0.0, 1.0, INTERNAL_MU_SAMPLES)
    out = np.zeros((TABLE_SIZE, TABLE_SIZE, 4), np.float64)
    for j, r in enumerate(np.linspace(0.0, 1.0, TABLE_SIZE)):
        a = float(alpha(r))
        for i, mu in enumerate(mus):
            vh, w = _reflectance_weights(mu, a)
            fc = (1.0 - vh) ** 5
            out[j, i, 0] = np.mean((1.0 - fc) * w)
            out[j, i, 1] = np.mean(fc * w)
        internal = [
            np.mean(fresnel_dielectric(vh, 1.0 / IOR) * w)
            for vh, w in (_reflectance_weights(mu, a) for mu in inner_mus)
        ]
        e = F0_DIELECTRIC * out[j, :, 0] + out[j, :, 1]
        out[j, :, 2] = 2.0 * np.mean(np.asarray(internal) * inner_mus)  # Mitsuba's sum
        out[j, :, 3] = 2.0 * np.trapezoid(e * mus, mus)
    return out.astype(np.float32)


def table_lookup(mu, roughness) -> np.ndarray:
    """Bilinear lookup of split_sum_table at (mu, roughness) arrays -> (..., 4), as the GPU's
    linear filter samples it (texel centres at i / (N - 1))."""
    t = split_sum_table().astype(np.float64)
    x = np.clip(np.asarray(mu, np.float64), 0, 1) * (TABLE_SIZE - 1)
    y = np.clip(np.asarray(roughness, np.float64), 0, 1) * (TABLE_SIZE - 1)
    x0 = np.minimum(np.floor(x).astype(int), TABLE_SIZE - 2)
    y0 = np.minimum(np.floor(y).astype(int), TABLE_SIZE - 2)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    return (1 - fy) * ((1 - fx) * t[y0, x0] + fx * t[y0, x0 + 1]) + fy * (
        (1 - fx) * t[y0 + 1, x0] + fx * t[y0 + 1, x0 + 1]
    )


def coat_scale(table_entry) -> np.ndarray:
    """1 / (eta^2 (1 - R_int)): the diffuse base's light, refracted out through the coat,
    with all the light the coat reflects back into it."""
    return 1.0 / (IOR**2 * (1.0 - table_entry[..., 2]))


def directional_albedo(table_entry, f0):
    """The specular lobe's albedo F0 A + B for the view angle and roughness looked up."""
    return np.asarray(f0) * table_entry[..., 0:1] + table_entry[..., 1:2]


def indirect_factors(albedo, roughness, metallic, cos_v) -> tuple[np.ndarray, np.ndarray]:
    """For the indirect light of a glossy (not Lambertian) material, (P, 3) each: the
    radiance its diffuse part reflects per unit irradiance, (1 - m) a/pi t(cos_v)
    (1 - E_mean) / (eta^2 (1 - R_int)) (light from all sides loses E_mean to the coat on
    the way in), and the specular lobe's directional albedo F0 A + B with
    F0 = (1 - m) 0.04 + m a, which multiplies the radiance from the mirror direction."""
    albedo = np.asarray(albedo, np.float64)
    metallic = np.asarray(metallic, np.float64)[..., None]
    entry = table_lookup(cos_v, roughness)
    t_v = 1.0 - directional_albedo(entry, F0_DIELECTRIC)
    diffuse = (
        (1.0 - metallic)
        * albedo
        / np.pi
        * t_v
        * (1.0 - entry[..., 3:4])
        * coat_scale(entry)[..., None]
    )
    f0 = (1.0 - metallic) * F0_DIELECTRIC + metallic * albedo
    return diffuse, directional_albedo(entry, f0)


def eval_brdf_cos(albedo, roughness, metallic, n, v, l) -> np.ndarray:
    """f(v, l) cos_l (RGB) of our BRDF for unit vectors (..., 3); 0 below the surface."""
    albedo = np.asarray(albedo, np.float64)
    roughness = np.asarray(roughness, np.float64)[..., None]
    metallic = np.asarray(metallic, np.float64)[..., None]
    cos_v = np.sum(n * v, axis=-1, keepdims=True)
    cos_l = np.sum(n * l, axis=-1, keepdims=True)
    h = v + l
    h = h / np.linalg.norm(h, axis=-1, keepdims=True)
    cos_h, vh = np.sum(n * h, axis=-1, keepdims=True), np.sum(v * h, axis=-1, keepdims=True)
    a = alpha(roughness)
    cv, cl = np.maximum(cos_v, 1e-6), np.maximum(cos_l, 1e-6)
    spec = ggx_d(cos_h, a) * smith_g1(cv, a) * smith_g1(cl, a) / (4.0 * cv)  # times cos_l
    tv = table_lookup(cos_v[..., 0], roughness[..., 0])
    tl = table_lookup(cos_l[..., 0], roughness[..., 0])
    t = lambda e: 1.0 - directional_albedo(e, F0_DIELECTRIC)
    plastic = (
        schlick(F0_DIELECTRIC, vh) * spec
        + albedo / np.pi * t(tv) * t(tl) * coat_scale(tv)[..., None] * cl
    )
    metal = schlick(albedo, vh) * spec
    glossy = (1.0 - metallic) * plastic + metallic * metal
    lambert = albedo / np.pi * cl
    diffuse = (roughness == 1.0) & (metallic == 0.0)
    return np.where((cos_v > 0) & (cos_l > 0), np.where(diffuse, lambert, glossy), 0.0)
