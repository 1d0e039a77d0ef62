#!/usr/bin/env python3
"""The closed-form Lambert radial integral of docs/physics.md against mpmath quadrature.

For a unit sphere seen from D = 1/sin(alpha) on the z axis (f = 1) and the sun s = (sin g, 0,
cos g), the ray of azimuth phi at angle theta from the axis hits the sphere at X (3-D
ray-sphere intersection, no use of the emission angle); the irradiance-weighted radial
integral is  I = ∫ mu0(X) sin(theta) cos(theta) dtheta / sin^2(alpha)  over a theta range.
docs/physics.md states  ∫ mu0 s ds = b [A - k B] + s_z [C + k D]  with s = sin(psi),
sin(theta) = k s, and the series for A and C; this script evaluates the series (as
src/integrate/footprint_lambert.rs does, 40 digits) and the definition (mpmath.quad, 40
digits) on rays of the transition, plateau and falloff, from the centre to the limb and over
inner pieces, and prints the worst relative difference. Run: python3 tests/mpmath/lambert_radial.py
"""
from mpmath import mp, mpf, sqrt, sin, cos, asin, atan2, pi, quad, binomial

mp.dps = 40


def definition(k, g, phi, s1, s2):
    """∫ mu0 sin(theta) cos(theta) dtheta / k^2 for sin(theta)/k from s1 to s2 (the ray geometry)."""
    D = 1 / k
    sx, sz = sin(g), cos(g)

    def f(theta):
        w = (sin(theta) * cos(phi), sin(theta) * sin(phi), -cos(theta))
        # |C + t w| = 1, C = (0, 0, D): t^2 - 2 D cos(theta) t + D^2 - 1 = 0, near root
        b = D * cos(theta)
        t = b - sqrt(b * b - (D * D - 1))
        X = (t * w[0], t * w[1], D + t * w[2])
        mu0 = sx * X[0] + sz * X[2]
        return mu0 * sin(theta) * cos(theta)

    t1, t2 = asin(k * s1), asin(k * s2)
    return quad(f, [t1, t2]) / (k * k)


def closed_form(k, g, phi, s1, s2, terms=60):
    sx, sz = sin(g), cos(g)
    b = sx * cos(phi)
    ca = sqrt(1 - k * k)
    eps = (k / ca) ** 2

    def A(s):
        return sum(binomial(mpf(1) / 2, j) * (-k * k) ** j * s ** (2 * j + 3) / (2 * j + 3) for j in range(terms))

    def B(s):
        m = sqrt(1 - s * s)
        return atan2(s, m) / 8 - s * m * (m * m - s * s) / 8

    def C(s):  # ∫_0^s s m cos(theta) ds = c Σ (1/2 choose j) eps^j (1 - m^(2j+3))/(2j+3)
        m = sqrt(1 - s * s)
        return ca * sum(binomial(mpf(1) / 2, j) * eps ** j * (1 - m ** (2 * j + 3)) / (2 * j + 3) for j in range(terms))

    def Dd(s):
        return s ** 4 / 4

    part = lambda s: b * (A(s) - k * B(s)) + sz * (C(s) + k * Dd(s))
    return part(s2) - part(s1)


worst = mpf(0)
rows = 0
for d in [mpf("1.5"), mpf(3), mpf(71), mpf(85), mpf("99.9"), mpf(1000), mpf(10) ** 6]:
    k = 1 / d
    if (k / sqrt(1 - k * k)) ** 2 > mpf("0.1"):
        continue  # outside the closed form's domain (tan^2 alpha <= 0.1)
    for gdeg in [0, 30, 60, 84, 90]:
        g = mpf(gdeg) * pi / 180
        for phi in [mpf("0.3"), mpf(2), mpf("2.9")]:
            for (s1, s2) in [(mpf(0), mpf(1)), (mpf(0), mpf("0.4")), (mpf("0.3"), mpf("0.95")), (mpf("0.9"), mpf(1))]:
                want = definition(k, g, phi, s1, s2)
                got = closed_form(k, g, phi, s1, s2)
                scale = abs(definition(k, g, phi, mpf(0), mpf(1))) + abs(want)
                rel = abs(got - want) / scale
                worst = max(worst, rel)
                rows += 1
print(f"{rows} rays: worst |closed form - quadrature| / scale = {mp.nstr(worst, 3)}")
assert worst < mpf("1e-14"), "the closed form disagrees with the quadrature"
