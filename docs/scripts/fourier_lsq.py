"""Least-squares Fourier series of a known frequency, shared by plate_shape_fit.py and
forced_plate_phase.py (pure Python: the project's machines have no numpy).

Coefficients are ordered [a0, c1, s1, c2, s2, ...] for
    y(t) = a0 + sum_{k=1..K} ( c_k cos(k w t) + s_k sin(k w t) ).
"""
import math


def row(t, w, harmonics):
    """Design-matrix row of y(t)."""
    r = [1.0]
    for k in range(1, harmonics + 1):
        r += [math.cos(k * w * t), math.sin(k * w * t)]
    return r


def derivative_row(t, w, harmonics):
    """Design-matrix row of (dy/dt)(t) / w."""
    r = [0.0]
    for k in range(1, harmonics + 1):
        r += [-k * math.sin(k * w * t), k * math.cos(k * w * t)]
    return r


def normal_matrix(rows):
    """A^T A of the design matrix given by its rows."""
    n = len(rows[0])
    return [[sum(r[i] * r[j] for r in rows) for j in range(n)] for i in range(n)]


def solve_normal(ata, rows, ys):
    """Least-squares coefficients for the data ys, given A^T A and the rows of A."""
    n = len(ata)
    atb = [sum(r[i] * y for r, y in zip(rows, ys)) for i in range(n)]
    return solve(ata, atb)


def fit(ts, ys, w, harmonics=3):
    """Least-squares coefficients of y(t) sampled at ts."""
    rows = [row(t, w, harmonics) for t in ts]
    return solve_normal(normal_matrix(rows), rows, ys)


def solve(a, b):
    """Gaussian elimination with partial pivoting, a x = b (a: list of rows)."""
    n = len(b)
    m = [r[:] + [b[i]] for i, r in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        m[c], m[p] = m[p], m[c]
        for r in range(c + 1, n):
            f = m[r][c] / m[c][c]
            for k in range(c, n + 1):
                m[r][k] -= f * m[c][k]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        x[r] = (m[r][n] - sum(m[r][k] * x[k] for k in range(r + 1, n))) / m[r][r]
    return x
