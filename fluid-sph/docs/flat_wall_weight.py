#!/usr/bin/env python3
"""Normal weight of the pairwise wall pressure force per unit wall length on a flat wall, for a
square lattice of fluid rows at distances gap + j (in dx) from the wall surface over three dummy
rows at -(k + 1/2) dx: sum over the fluid rows of 2 V_i b_i sum_k V_k g_ik (y_i - y_k), with and
without the first-moment normalisation b_i (Wendland C2, h = 1.3 dx). It is 1 for gap = 1/2,
the lattice's own position, and measures how the wall force depends on the distance of the first
fluid layer. Plain Python 3.
"""
import math

H = 1.3
SUP = 2 * H
A7 = 7 / (4 * math.pi * H * H)


def gfac(r):
    q = r / H
    return A7 * (-5 * q) * (1 - q / 2) ** 3 / H / r if 0 < q < 2 else 0.0


def weight(gap, normalise=True, layers=3):
    total = 0.0
    for j in range(6):
        yi = gap + j
        m1 = wy = 0.0
        for k in range(-8, 9):
            for jj in range(10):  # fluid rows
                ddy = yi - (gap + jj)
                r2 = k * k + ddy * ddy
                if 0 < r2 < SUP * SUP:
                    m1 += gfac(math.sqrt(r2)) * r2
            for kk in range(layers):  # dummy rows
                ddy = yi + kk + 0.5
                r2 = k * k + ddy * ddy
                if r2 < SUP * SUP:
                    g = gfac(math.sqrt(r2))
                    m1 += g * r2
                    wy += g * ddy
        b = min(max(-2 / m1, 0.5), 2.0) if normalise else 1.0
        total += 2 * b * wy
    return -total


if __name__ == '__main__':
    print('first-layer distance [dx]  weight (normalised)  weight (plain)')
    for gap in [0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.7]:
        print(f'{gap:10.2f} {weight(gap):20.4f} {weight(gap, False):16.4f}')
