#!/usr/bin/env python3
"""Added mass and damping of a cylinder oscillating inside a fixed concentric cylinder in a
viscous fluid: the exact solution of the linearised (unsteady Stokes) problem, to compare with
the `oscillating_cylinder` example of fluid-sph.

    python3 docs/scripts/oscillating_cylinder.py A B NU F [RHO]
    python3 docs/scripts/oscillating_cylinder.py 0.05 0.15 1e-3 2.0

A, B: inner and outer radius [m], NU: kinematic viscosity [m²/s], F: frequency [Hz],
RHO: density [kg/m³] (default 1000). Needs mpmath (`pip install mpmath`).

The inner cylinder translates with velocity U e^{iωt} along x. With the stream function
ψ = F(r) sin θ e^{iωt} (u_r = ψ_θ / r, u_θ = −ψ_r) the vorticity equation ∂ω/∂t = ν ∇²ω gives

    F(r) = c1 r + c2 / r + c3 I1(λr) + c4 K1(λr),   λ² = iω/ν,

with no slip on both walls: F(a) = a U, F'(a) = U, F(b) = F'(b) = 0. The θ-momentum equation
gives the pressure p = −iωρ (c1 r − c2 / r) cos θ (the rotational part carries none), the
wall's normal viscous stress vanishes, its shear stress is −μ F''(a) sin θ and the wall
vorticity is −F''(a) sin θ, so the force on the inner cylinder per unit length is

    F_x = π a [−p̂(a) + μ F''(a)] = iωρ π [c1 a² − c2 + a (c3 I1(λa) + c4 K1(λa))] U.

Written as F_x = −m_d (k_a dU/dt + k_d ω U), m_d = ρπa², it gives the added-mass coefficient
k_a and the damping coefficient k_d. For b → ∞ it tends to Stokes' (1851) result
k = k_a − i k_d = 1 + 4 K1(λa) / (λa K0(λa)) (Landau & Lifshitz, Fluid Mechanics, §24), which
the script prints as a check; for ν → 0 to the potential-flow value (b² + a²)/(b² − a²).
The same problem is solved by Chen, Wambsganss & Jendrzejczyk, J. Appl. Mech. 43 (1976) 325.
"""
import sys

import mpmath as mp

mp.mp.dps = 40


def coefficients(a, b, nu, f):
    """(k_a, k_d) of the confined problem, then those of its pressure and its shear-stress parts."""
    w = 2 * mp.pi * f
    lam = mp.sqrt(1j * w / nu)

    # I1 and K1 scaled by their values at the far wall and the body, so that the 4 × 4
    # system stays well conditioned when λa and λb are large
    zb, za = lam * b, lam * a
    s_i, s_k = mp.besseli(1, zb), mp.besselk(1, za)

    def i1(z):
        return mp.besseli(1, z) / s_i

    def k1(z):
        return mp.besselk(1, z) / s_k

    def di1(z):  # d/dz I1 = I0 − I1/z
        return (mp.besseli(0, z) - mp.besseli(1, z) / z) / s_i

    def dk1(z):  # d/dz K1 = −K0 − K1/z
        return (-mp.besselk(0, z) - mp.besselk(1, z) / z) / s_k

    rows = []
    rhs = []
    for r, value, slope in ((a, a, 1), (b, 0, 0)):
        z = lam * r
        rows.append([r, 1 / r, i1(z), k1(z)])
        rhs.append(value)
        rows.append([1, -1 / r**2, lam * di1(z), lam * dk1(z)])
        rhs.append(slope)
    c = mp.lu_solve(mp.matrix(rows), mp.matrix(rhs))
    # F_x / (ρ U) = iω π bracket = −π a² (k_a iω + k_d ω); the pressure part of the bracket
    # is c1 a² − c2, the wall shear stress's a G(a)
    parts = [c[0] * a**2 - c[1], a * (c[2] * i1(za) + c[3] * k1(za))]
    out = []
    for bracket in (parts[0] + parts[1], parts[0], parts[1]):
        force_over = 1j * w * mp.pi * bracket
        out.append(float(-mp.im(force_over) / (w * mp.pi * a**2)))
        out.append(float(-mp.re(force_over) / (w * mp.pi * a**2)))
    return out


def stokes_unbounded(a, nu, f):
    w = 2 * mp.pi * f
    za = mp.sqrt(1j * w / nu) * a
    k = 1 + 4 * mp.besselk(1, za) / (za * mp.besselk(0, za))
    return float(mp.re(k)), float(-mp.im(k))


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    a, b, nu, f = (float(s) for s in sys.argv[1:5])
    rho = float(sys.argv[5]) if len(sys.argv) > 5 else 1000.0
    w = 2 * mp.pi * f
    k_a, k_d, pa, pd, va, vd = coefficients(a, b, nu, f)
    delta = float(mp.sqrt(2 * nu / w))
    print(f"a = {a} m, b = {b} m, nu = {nu} m^2/s, f = {f} Hz: Stokes layer sqrt(2 nu/omega) = {delta:.5f} m")
    print(f"confined (exact):          k_a = {k_a:.5f}, k_d = {k_d:.5f}")
    print(f"  pressure part:            k_a = {pa:.5f}, k_d = {pd:.5f}")
    print(f"  wall shear stress part:   k_a = {va:.5f}, k_d = {vd:.5f}")
    print(f"  potential flow (nu -> 0): k_a = {(b * b + a * a) / (b * b - a * a):.5f}, k_d = 0")
    ua, ud = stokes_unbounded(a, nu, f)
    print(f"unbounded (Stokes 1851):   k_a = {ua:.5f}, k_d = {ud:.5f}")
    ka_big, kd_big = coefficients(a, 40 * a, nu, f)[:2]
    print(f"  check, b = 40 a:          k_a = {ka_big:.5f}, k_d = {kd_big:.5f}")
    m_d = rho * float(mp.pi) * a * a
    print(f"per metre of amplitude X0 (X = X0 sin wt): in-phase (with X) force {m_d * k_a * float(w) ** 2:.4f} N/m per m, "
          f"quadrature (with -U) {m_d * k_d * float(w) ** 2:.4f} N/m per m")


if __name__ == "__main__":
    main()
