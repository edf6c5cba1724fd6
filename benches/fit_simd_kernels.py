#!/usr/bin/env python3
"""The tables and polynomial fits of src/physics/simd_math.rs's AVX-512 kernels (exp2, exp2m1,
exp2_pair, ln), regenerated and checked in high precision:

    pip install mpmath && python3 benches/fit_simd_kernels.py

Each polynomial is the Chebyshev interpolant (degree d, d + 1 Chebyshev nodes) of the smooth
remainder, rounded to doubles; the script prints the coefficients and the worst error of the
rounded polynomial itself (exact arithmetic), on a dense grid of its interval. The kernels'
end-to-end errors (ulps against libm) are measured by tests/suite/traction_simd.rs.
"""

import mpmath as mp

mp.mp.dps = 50


def remainder(f, zero_value):
    """f evaluated at 300 digits (its removable singularity at 0 given)."""

    def g(r):
        if abs(r) < mp.mpf(10) ** -80:
            return zero_value
        with mp.workdps(300):
            return +f(r)

    return g


def cheb_fit(f, a, b, d):
    """Monomial coefficients of the degree-d interpolant of f at Chebyshev nodes of [a, b]."""
    n = d + 1
    xs = [(a + b) / 2 + (b - a) / 2 * mp.cos(mp.pi * (k + mp.mpf(1) / 2) / n) for k in range(n)]
    m = mp.matrix([[x**i for i in range(n)] for x in xs])
    c = mp.lu_solve(m, mp.matrix([f(x) for x in xs]))
    return [c[i] for i in range(n)]


def worst(f, coefs, a, b, relative=False, n=4000):
    """Max |p(x) − f(x)| (over |f(x)| if relative) of the double-rounded polynomial."""
    cd = [mp.mpf(float(c)) for c in coefs]
    w = mp.mpf(0)
    for k in range(n + 1):
        x = a + (b - a) * k / n
        e = abs(sum(c * x**i for i, c in enumerate(cd)) - f(x))
        if relative and f(x) != 0:
            e /= abs(f(x))
        w = max(w, e)
    return w


def show(name, values):
    print(f"{name} = [")
    for v in values:
        print(f"    {float(v)!r},")
    print("]")


ln2 = mp.log(2)
r_exp = mp.mpf(1) / 32 * (1 + mp.mpf("1e-9"))  # |a − n/16| ≤ 1/32
exp2m1 = lambda r: mp.mpf(2) ** r - 1

# exp2: (2^r − 1)/r, degree 5.
k = cheb_fit(remainder(lambda r: exp2m1(r) / r, ln2), -r_exp, r_exp, 5)
show("EXP2_K", k)
print("  max |error| of 2^r - 1:", mp.nstr(worst(exp2m1, [0] + k, -r_exp, r_exp), 3))

# exp2m1: ln2 held as the constant term, ((2^r − 1)/r − ln2)/r of degree 5.
k1 = cheb_fit(remainder(lambda r: (exp2m1(r) / r - ln2) / r, ln2**2 / 2), -r_exp, r_exp, 5)
full = [0, mp.mpf(float(ln2))] + k1
show("EXP2M1_K", full[1:])
print("  max relative error of 2^r - 1:", mp.nstr(worst(exp2m1, full, -r_exp, r_exp, relative=True), 3))

show("EXP2_T", [mp.mpf(2) ** (mp.mpf(j) / 16) for j in range(16)])
show("EXP2_T_LO", [mp.mpf(2) ** (mp.mpf(j) / 16) - mp.mpf(float(mp.mpf(2) ** (mp.mpf(j) / 16))) for j in range(16)])
show("EXP2_T_NEG", [mp.mpf(2) ** (-mp.mpf(j) / 16) for j in range(16)])

# ln: m ∈ [0.75, 1.5), c_j = (12 + j)/16 nearest m, r = m/c − 1 with |r| ≤ 1/24.
inv_c = [float(mp.mpf(16) / (12 + j)) if j <= 12 else 1.0 for j in range(16)]
show("LN_INV_C", inv_c)
show("LN_C", [-mp.log(mp.mpf(x)) for x in inv_c])
r_ln = mp.mpf("0.0418")
g = cheb_fit(remainder(lambda r: (mp.log1p(r) - r) / r**2, -mp.mpf(1) / 2), -r_ln, r_ln, 8)
show("LN_G", g)
print("  max relative error of ln(1 + r):", mp.nstr(worst(mp.log1p, [0, 1] + g, -r_ln, r_ln, relative=True), 3))
