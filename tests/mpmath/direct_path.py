#!/usr/bin/env python3
"""The 40-digit references of tests/direct_path.rs (the frame-by-frame path's near-surface
whole disk, the centre pixel at g = 89.999° and 90.001°, Lommel–Seeliger's whole disk where
the terminator touches the limb and its crescent at g = 179.9°), independent of lunacam's code.

Whole disk, E = ∫ L cos θ dω over the visible, sunlit cap: a surface integral in the
colatitude γ about the sub-camera point (dω = μ dA/D², cos θ = (d − R cos γ)/D,
μ = (d cos γ − R)/D), Lambert's azimuth integral of max(0, sin γ sin g cos φ + cos γ cos g)
in closed form, the γ range split where the terminator touches the circle; Lommel–Seeliger by
a nested 2-D quad. A second, unrelated method (image-plane polar (θ, φ) with an explicit
ray–sphere intersection, `lambert_image`) agreed to 1e-27 at d/R − 1 = 7.6e-6, g = 0° and 45°.
Pixel: image-plane (x, y) over [−a, a]², each row clipped to the disk and to the lit side of
the terminator (found by bisection), W = 1/(1 + r²)², divided by G_pix = 4(a/s)atan(a/s);
Lommel–Seeliger's with μ₀/(μ₀ + μ) in place of μ₀ (`lommel`).
Inputs are the f64 values exactly (R = 1737.4e3 m, d as printed, g = the f64 nearest the
decimal degrees; the Lommel–Seeliger tables take the sun as lunacam builds it from g,
`sun_f64`); albedo 0.12, E = 1361 W m⁻². Run: python3 tests/mpmath/direct_path.py
(mpmath ≥ 1.3; about a minute), or `python3 tests/mpmath/direct_path.py ls` for the
Lommel–Seeliger tables alone.
"""
import sys
from mpmath import mp, mpf, sqrt, sin, cos, acos, asin, atan, pi, quad, radians, atan2, findroot

mp.dps = 50

def lit_azimuth(a, b):
    # ∫_{-π}^{π} max(0, a cosφ + b) dφ, a ≥ 0
    if a <= abs(b):
        return 2*pi*b if b > 0 else mpf(0)
    p0 = acos(-b/a)
    return 2*(b*p0 + a*sin(p0))

def sun(gdeg):
    g = radians(mpf(float(gdeg)))
    return sin(g), cos(g)

def sun_f64(gdeg):
    """The sun as lunacam's `Sun::direction` builds it: the angle from the nearest of 0°, 90°,
    180° (exact in f64 there), converted to radians in f64 as Rust's to_radians does
    (x·(π/180), each rounded), then its sine and cosine exactly. It differs from `sun` by
    the rounding of that f64 angle, which a thin crescent (g = 179.9°) amplifies."""
    import math
    g = float(gdeg)
    if g == 90.0:
        return mpf(1), mpf(0)
    if 135.0 <= g <= 180.0:
        r = mpf((180.0 - g) * (math.pi / 180.0))
        return sin(r), -cos(r)
    if 45.0 <= g < 135.0:
        r = mpf((g - 90.0) * (math.pi / 180.0))
        return cos(r), -sin(r)
    r = mpf(g * (math.pi / 180.0))
    return sin(r), cos(r)

def lambert_surface(R, d, gdeg, A=mpf('0.12'), Es=mpf(1361)):
    R, d = mpf(R), mpf(d)
    sx, sz = sun(gdeg)
    gmax = acos(R/d)
    def f(gam):
        D2 = d*d + R*R - 2*d*R*cos(gam)
        mu = (d*cos(gam) - R)
        ct = (d - R*cos(gam))
        return mu*ct/(D2*D2) * R*R*sin(gam) * lit_azimuth(sin(gam)*sx, cos(gam)*sz)
    pts = [mpf(0), gmax]
    # kink where sinγ sx = |cosγ sz|
    gk = atan2(abs(sz), sx) if sx > 0 else None
    if gk is not None and 0 < gk < gmax:
        pts = [mpf(0), gk, gmax]
    return A/pi*Es*quad(f, pts)

def lommel_surface(R, d, gdeg, A=mpf('0.12'), Es=mpf(1361), sun=sun):
    R, d = mpf(R), mpf(d)
    sx, sz = sun(gdeg)
    gmax = acos(R/d)
    def inner(gam):
        D2 = d*d + R*R - 2*d*R*cos(gam)
        D = sqrt(D2)
        mu = (d*cos(gam) - R)/D
        ct = (d - R*cos(gam))/D
        a, b = sin(gam)*sx, cos(gam)*sz
        if a <= abs(b):
            if b <= 0: return mpf(0)
            lo, hi = mpf(0), pi
        else:
            lo, hi = mpf(0), acos(-b/a)
        g = lambda ph: (a*cos(ph)+b)/((a*cos(ph)+b)+mu)
        return 2*quad(g, [lo, hi]) * mu*ct/D2*R*R*sin(gam)
    pts = [mpf(0), gmax]
    gk = atan2(abs(sz), sx) if sx > 0 else None
    if gk is not None and 0 < gk < gmax:
        pts = [mpf(0), gk, gmax]
    return A/(4*pi)*Es*quad(inner, pts)

def lambert_image(R, d, gdeg, A=mpf('0.12'), Es=mpf(1361)):
    """Image-plane polar: ray at angle θ from −z, azimuth φ; explicit intersection."""
    R, d = mpf(R), mpf(d)
    sx, sz = sun(gdeg)
    al = asin(R/d)
    def mu0(th, ph):
        w = (sin(th)*cos(ph), sin(th)*sin(ph), -cos(th))
        bb = d*cos(th)
        t = (d*d - R*R)/(bb + sqrt(max(mpf(0), bb*bb - (d*d - R*R))))
        X = (t*w[0]/R, t*w[1]/R, (d + t*w[2])/R)
        return max(mpf(0), sx*X[0] + sz*X[2])
    # θ near α: substitute θ = α − (α)·v², smooth √ at the limb
    def f_th(v, ph):
        th = al*(1 - v*v)
        return mu0(th, ph)*sin(th)*cos(th)*2*al*v
    if sx == 0:
        return A/pi*Es*2*pi*quad(lambda v: f_th(v, 0), [0, 1])
    return A/pi*Es*2*quad(lambda ph: quad(lambda v: f_th(v, ph), [0, 1]), [0, pi/2, pi])


# --- the pixel ---


def pixel(R, d, gdeg, a, A=mpf('0.12'), E=mpf(1361), sun=sun, lommel=False):
    """Lambert's centre pixel, or with `lommel` Lommel–Seeliger's: L = A/(4π)·E·μ₀/(μ₀ + μ),
    μ = √disc/(R√q) at the hit point (d − t·q = √disc exactly, t the ray's parameter)."""
    R, d, a = mpf(R), mpf(d), mpf(a)
    sx, sz = sun(gdeg)
    h2 = (d - R) * (d + R)
    rho = R / sqrt(h2)
    def mu0(x, y):
        q = 1 + x * x + y * y
        disc = R * R * q - d * d * (x * x + y * y)
        t = h2 / (d + sqrt(max(disc, mpf(0))))
        return (sx * t * x + sz * (d - t)) / R
    def mu(x, y):
        q = 1 + x * x + y * y
        disc = R * R * q - d * d * (x * x + y * y)
        return sqrt(max(disc, mpf(0))) / (R * sqrt(q))
    xl = lambda y: sqrt(max(rho * rho - y * y, mpf(0)))
    if lommel:
        W = lambda x, y: 1 / (1 + x * x + y * y) ** 2 / (mu0(x, y) + mu(x, y))
    else:
        W = lambda x, y: 1 / (1 + x * x + y * y) ** 2
    def root(f, lo, hi):
        flo = f(lo)
        for _ in range(mp.prec + 10):
            m = (lo + hi) / 2
            if (f(m) > 0) == (flo > 0): lo = m
            else: hi = m
        return (lo + hi) / 2
    def inner(y):
        xr = min(a, xl(y))
        xlft = -xr
        if mu0(xr, y) <= 0:
            return mpf(0)
        if mu0(xlft, y) >= 0:
            xt = xlft
        else:
            xt = root(lambda x: mu0(x, y), xlft, xr)
        return quad(lambda x: mu0(x, y) * W(x, y), [xt, xr])
    ytop = min(a, rho)
    pts = [mpf(0), ytop]
    if rho > a:
        yc = sqrt(rho * rho - a * a)
        if yc < ytop: pts.append(yc)
    # terminator meets the limb: mu0 at the limb point (x_l(y), y) changes sign
    f_limb = lambda y: mu0(xl(y), y)
    ys = [ytop * k / 64 for k in range(65)]
    for y0, y1 in zip(ys, ys[1:]):
        if (f_limb(y0) > 0) != (f_limb(y1) > 0):
            pts.append(root(f_limb, y0, y1))
        if rho > a:
            fa = lambda y: mu0(a, y) if a < xl(y) else mpf(-1)
        else:
            fa = None
    if rho > a:
        yc = sqrt(rho * rho - a * a)
        fa = lambda y: mu0(a, y)
        ys2 = [yc * k / 64 for k in range(65)]
        for y0, y1 in zip(ys2, ys2[1:]):
            if (fa(y0) > 0) != (fa(y1) > 0):
                pts.append(root(fa, y0, y1))
    pts = sorted(set(pts))
    num = 2 * quad(inner, pts)
    s = sqrt(a * a + 1)
    den = 4 * (a / s) * atan(a / s)
    return (A / (4 * pi) if lommel else A / pi) * E * num / den, pts


R = 1737400.0
BODY = [('lambertian', 0.0, 1737401.7373999998), ('lambertian', 60.0, 1737401.7373999998),
        ('lambertian', 0.0, 1737404.4967093233), ('lambertian', 0.0, 1737413.142680237),
        ('lambertian', 0.0, 1737417.4656818288), ('lambertian', 0.0, 1737421.7886941766),
        ('lambertian', 45.0, 1737413.142680237), ('lambertian', 45.0, 1737417.4656818288),
        ('lommel-seeliger', 0.0, 1737404.4967093233), ('lommel-seeliger', 45.0, 1737417.4656818288)]
PIXEL = [(89.999, 437623317.3790146, 1e-4), (90.001, 437623317.3790146, 1e-4)]
# Lommel–Seeliger's whole disk where the terminator touches the limb (g a hair above α, the
# angular radius): the repro of session 7 (g = 60°, d = 1.1561 R) and the worst two of a sweep
# of g = α + 1e-4 … 3° at d/R = 1.0001 … 58 (g = α + 0.1° at d = 1.8e6 m; α + 0.001° at
# 3.47e6 m), printed to 40 digits; the sun as lunacam builds it (`sun_f64`)
BODY_LS_TANGENT = [(60.0, 2008643.9812425086), (74.94502246566508, 1.8e6),
                   (30.046769268770866, 3.47e6)]
# the same far out (α ≈ 1° and below), where the arcs path declines the disk (the limb's largest
# μ₀ below 0.05) and the polar path's Duffy corner takes the tangency: g = α + 0.001° and
# α + 0.003° at d = 1e8 m (the open defect of docs/numerics.md), and α + 0.001° at 1e9 m (the
# worst of a sweep g = α + 1e-4 … 3°, d = 1e7 … 1e9 m); g as lunacam's α in degrees plus the step
BODY_LS_TANGENT_FAR = [(0.9965069608153241, 1e8), (0.9985069608153241, 1e8),
                       (0.10054573740684834, 1e9)]
# and the centre pixel there (g = α + 0.001° at 1e8 m) reaching the terminator–limb corner: a/f =
# 1.1·ρ (the whole disk inside) and 0.9995·ρ (the limb crossing the edges), ρ = tan α
PIXEL_LS_TANGENT_FAR = [(0.9965069608153241, 1e8, 0.019114285097373424),
                        (0.9965069608153241, 1e8, 0.017367934504386125)]
# Lommel–Seeliger's whole disk at g = 179.9°: frames 250, 253, 265, 302, 349 of
# configs/half-moon.toml with the law and the phase changed (the crescent 3e-4 rad wide)
BODY_LS_CRESCENT = [1047202167.3667054, 1223476616.4888034, 2280268923.026198,
                    15570042883.492418, 178811692969.4938]
# and the centre pixel (u = 1e-4) of frames 302 (transition) and 349 (falloff) of that run
PIXEL_LS_CRESCENT = [15570042883.492418, 178811692969.4938]

if __name__ == '__main__':
    # `direct_path.py ls` prints the Lommel–Seeliger tables alone (about four minutes)
    if sys.argv[1:] == ['ls']:
        for g, d in BODY_LS_TANGENT + BODY_LS_TANGENT_FAR:
            mp.dps = 45
            v = lommel_surface(R, mpf(d), repr(g), sun=sun_f64)
            print('lommel-seeliger', g, repr(d), mp.nstr(v, 40, min_fixed=-5), flush=True)
        for d in BODY_LS_CRESCENT:
            mp.dps = 45
            v = lommel_surface(R, mpf(d), '179.9', sun=sun_f64)
            print('lommel-seeliger', 179.9, repr(d), mp.nstr(v, 40, min_fixed=-5), flush=True)
        for d in PIXEL_LS_CRESCENT:
            mp.dps = 40
            v, _ = pixel(R, d, '179.9', 1e-4, sun=sun_f64, lommel=True)
            print('pixel lommel-seeliger', 179.9, repr(d), 1e-4, mp.nstr(v, 30, min_fixed=-5),
                  flush=True)
        for g, d, a in PIXEL_LS_TANGENT_FAR:
            mp.dps = 40
            v, _ = pixel(R, d, repr(g), a, sun=sun_f64, lommel=True)
            print('pixel lommel-seeliger', g, repr(d), a, mp.nstr(v, 30, min_fixed=-5),
                  flush=True)
        sys.exit(0)
    for law, g, d in BODY:
        mp.dps = 50 if law == 'lambertian' else 30
        f = lambert_surface if law == 'lambertian' else lommel_surface
        print(law, g, repr(d), mp.nstr(f(R, mpf(d), repr(g)), 25), flush=True)
    for g, d, a in PIXEL:
        mp.dps = 40
        v, _ = pixel(R, d, repr(g), a)
        print('pixel', g, repr(d), a, mp.nstr(v, 25), flush=True)
