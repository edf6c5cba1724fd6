#!/usr/bin/env python3
"""numpy peer of the traction integrand: Roelands viscosity + limiting-shear law over the
nodes of the pole-centred inside rule, evaluations per second on ONE core.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 python3 benches/numpy_peer.py

(the script also pins those variables and its own CPU affinity to one core before importing
numpy). Needs numpy only. Compare with `cargo bench --bench traction_simd`, run back to back.

The integrand per node, with Design::default()'s fluid (Lubricant::table3):
    tau_L = tau_L0 + zeta p
    ln eta = ln eta_inf + (1 + p/cp)^z1 ln(eta0/eta_inf)            (Roelands, Eq. 19)
    x = eta |V| / (tau_L H),  tau = tau_L (1 - exp(-x)) = -tau_L expm1(-x)
    sum += w tau                                                    (Eq. 17's weighted sum)
The nodes are those of src/physics/traction.rs's inside rule for ContactState::example()
with the pole at |P| = 0.4 (64 rays x 24 Gauss-Legendre radial nodes, rho = rho_max (1 - u^2),
without the edge grading), generated once; only the integrand and the weighted sum are
timed, in cache-sized blocks with preallocated buffers (numpy's best case: the Rust figure
also generates its nodes).
"""

import os
import sys
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[var] = "1"
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})

import numpy as np  # noqa: E402

# Lubricant::table3() (Design::default()'s fluid).
ETA0, ETA_INF, CP, Z1, TAU_L0, ZETA = 3.25e-3, 6.31e-5, 1.96e8, 0.85, 0.02e9, 0.085
# ContactState::example() with the pole at |P| = 0.4, angle 1.2.
A, B, P0, H, OMEGA = 0.9e-3, 2.8e-3, 2.0e9, 3.5e-7, 65.0
POLE_R, POLE_ANG = 0.4, 1.2
N_ANGLE, N_RADIAL = 64, 24


def nodes():
    """(p, |V|, weight) of the inside rule's edge panel, flattened."""
    t, w = np.polynomial.legendre.leggauss(N_RADIAL)
    t, w = 0.5 * (1.0 - t), 0.5 * w
    up, vp = POLE_R * np.cos(POLE_ANG), POLE_R * np.sin(POLE_ANG)
    one_m_p2 = 1.0 - (up * up + vp * vp)
    phi = (np.arange(N_ANGLE) + 0.5) * 2.0 * np.pi / N_ANGLE
    s, c = np.sin(phi), np.cos(phi)
    pd = up * c + vp * s
    sq = np.sqrt(pd * pd + one_m_p2)
    rho_max = sq - pd
    sp = np.sqrt(B * B * s * s + A * A * c * c)
    u = t[None, :]
    rho = rho_max[:, None] * (1.0 - u * u)
    root = np.sqrt(np.maximum(rho_max[:, None] * (2.0 * sq[:, None] - rho_max[:, None] * u * u), 0.0)) * u
    p = P0 * root
    v = OMEGA * sp[:, None] * rho
    wt = w[None, :] * 2.0 * rho_max[:, None] * u * rho
    return p.ravel(), v.ravel(), wt.ravel()


def main():
    p1, v1, w1 = nodes()
    block = 8192
    reps = -(-block // p1.size)
    p = np.tile(p1, reps)[:block].copy()
    v = np.tile(v1, reps)[:block].copy()
    w = np.tile(w1, reps)[:block].copy()
    ln_eta_inf, big_l, inv_h = np.log(ETA_INF), np.log(ETA0 / ETA_INF), 1.0 / H
    tau_l = np.empty(block)
    x = np.empty(block)
    y = np.empty(block)

    def integrand():
        np.multiply(p, ZETA, out=tau_l)
        np.add(tau_l, TAU_L0, out=tau_l)
        np.multiply(p, 1.0 / CP, out=y)
        np.log1p(y, out=y)
        np.multiply(y, Z1, out=y)
        np.exp(y, out=y)  # (1 + p/cp)^z1
        np.multiply(y, big_l, out=y)
        np.add(y, ln_eta_inf, out=y)
        np.exp(y, out=y)  # eta
        np.multiply(y, v, out=x)
        np.multiply(x, inv_h, out=x)
        np.divide(x, tau_l, out=x)  # x = eta |V| / (tau_L H)
        np.negative(x, out=x)
        np.expm1(x, out=x)
        np.multiply(x, tau_l, out=x)  # -tau
        return -np.dot(x, w)

    # Check against the scalar formula on a few nodes.
    ref = sum(
        w[i] * (TAU_L0 + ZETA * p[i]) * -np.expm1(
            -np.exp(ln_eta_inf + (1 + p[i] / CP) ** Z1 * big_l) * v[i] / ((TAU_L0 + ZETA * p[i]) * H)
        )
        for i in range(block)
    )
    got = integrand()
    assert abs(got - ref) <= 1e-12 * abs(ref), (got, ref)

    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 3.0
    best, best_cpu = 0.0, 0.0
    for _ in range(5):
        n = 0
        t0, c0 = time.perf_counter(), time.thread_time()
        while time.perf_counter() - t0 < seconds / 5:
            integrand()
            n += block
        best = max(best, n / (time.perf_counter() - t0))
        best_cpu = max(best_cpu, n / (time.thread_time() - c0))
    print(
        f"numpy {np.__version__}: {best / 1e6:.1f} M evaluations/s on one core, wall "
        f"({best_cpu / 1e6:.1f} per thread CPU second; best of 5)"
    )


if __name__ == "__main__":
    main()
