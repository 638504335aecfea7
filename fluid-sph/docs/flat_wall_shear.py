#!/usr/bin/env python3
"""Shear force per unit wall length that the no-slip dummy walls transmit on a flat wall, for a
square lattice of fluid rows at distances gap + j (in dx) from the wall surface over three dummy
rows at -(k + 1/2) dx, in the linear shear flow u = y (Wendland C2, h = 1.3 dx, Morris' viscous
pair term 2 mu r^2/(r^2 + eta h^2) with 2 mu = 1, eta = 0.01, and the Laplacian normalisation
c_i of the fluid particle), over the exact mu du/dy = 1/2. The velocity jump of a pair across
the wall is
  * mirror:   2 (u_i - u_wall)              (the pairwise mirror of crate::dummy_walls),
  * linear:   u_i - u(y_k) = y_i + d_k      (the exact continuation of the linear profile; Morris,
                                             Fox & Zhu 1997 with beta = 1 + d_k/d_i uncapped),
  * Morris:   min(beta_max, 1 + d_k/d_i) u_i (their capped form, beta_max = 1.5 and 3).
It is 1 for an exact wall shear. It shows how the viscous wall force depends on the distance of
the first fluid layer, as flat_wall_weight.py does for the pressure force. Plain Python 3.
"""
import os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from flat_wall_weight import H, SUP, gfac  # noqa: E402

ETA = 0.01


def shear(gap, jump, layers=3):
    total = 0.0
    for j in range(6):
        yi = gap + j
        m2 = fw = 0.0
        for k in range(-8, 9):
            for jj in range(12):  # fluid rows
                ddy = yi - (gap + jj)
                r2 = k * k + ddy * ddy
                if 0 < r2 < SUP * SUP:
                    m2 += gfac(r2 ** 0.5) * r2 * r2 / (r2 + ETA * H * H)
            for kk in range(layers):  # dummy rows
                dk = kk + 0.5
                ddy = yi + dk
                r2 = k * k + ddy * ddy
                if r2 < SUP * SUP:
                    g = gfac(r2 ** 0.5)
                    kappa = r2 / (r2 + ETA * H * H)
                    m2 += g * r2 * kappa
                    fw += g * kappa * jump(yi, dk)
        c = min(max(-2 / m2, 0.5), 2.0)
        total += c * fw
    return -total / 0.5


JUMPS = [
    ('mirror', lambda yi, dk: 2 * yi),
    ('linear', lambda yi, dk: yi + dk),
    ('Morris 1.5', lambda yi, dk: min(1.5, 1 + dk / yi) * yi),
    ('Morris 3', lambda yi, dk: min(3.0, 1 + dk / yi) * yi),
]

if __name__ == '__main__':
    print('first-layer distance [dx] ' + ' '.join(f'{name:>11}' for name, _ in JUMPS))
    for gap in [0.35, 0.4, 0.45, 0.5, 0.55, 0.6]:
        print(f'{gap:25.2f} ' + ' '.join(f'{shear(gap, f):11.4f}' for _, f in JUMPS))
