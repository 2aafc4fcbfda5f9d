#!/usr/bin/env python3
"""Reference data for ergo_core::trig, computed with mpmath.

For f64, fits the polynomials that trig.rs uses (Chebyshev fits of
S(z) = (sin r - r)/r^3 and C(z) = (cos r - 1 + z/2)/z^2 in z = r^2 on
|r| <= pi/4, 6 coefficients each, with the worst relative error of the
resulting sin and cos), derives the Cody-Waite split of pi/2 (P1 and P2 with
42 significant bits, P3 rounded to 53), enumerates every k of the reduced
range to find the double closest to a nonzero multiple k pi/2 (the worst
case of the reduction). For f64 and f32 (whose sincos is libm's), writes correctly
rounded sin and cos (300-bit mpmath, rounded to nearest in the format) at
arguments that test the kernel, as IEEE bit patterns [x, sin x, cos x]: a grid over the reduced range, the format
numbers next to every multiple of pi/2 in it (three on each side for
|k| <= 16), the enumerated worst cases,
numbers near the quadrant boundaries (odd multiples of pi/4), tiny numbers,
and both ends of the range.

Usage: pip install mpmath numpy; python3 tests/refgen/trig_ref.py
"""

import json
import pathlib

import mpmath as mp
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
mp.mp.prec = 300
PIO2 = mp.pi / 2

# (name, numpy type, significand bits, bits of P1 and P2, |k| bound 2^K,
#  range of the test points, coefficients of S and of C; None: libm's sincosf)
FORMATS = [
    ("f64", np.float64, 53, 42, 10, 1024.0, 6),
    ("f32", np.float32, 24, None, 4, 16.0, None),
]
# The polynomials' interval: |r| <= pi/4 and a little, since k = round(x 2/pi)
# is computed in the format.
R = mp.pi / 4 * (1 + mp.mpf(2) ** -20)


def s_of_z(z):
    """S(z) = (sin r - r) / r^3 with z = r^2."""
    if z == 0:
        return -mp.mpf(1) / 6
    r = mp.sqrt(z)
    return (mp.sin(r) - r) / (r * z)


def c_of_z(z):
    """C(z) = (cos r - 1 + z/2) / z^2 with z = r^2."""
    if z == 0:
        return mp.mpf(1) / 24
    r = mp.sqrt(z)
    return (mp.cos(r) - 1 + z / 2) / (z * z)


def fit(f, n, dt):
    """n coefficients (ascending in z) of the Chebyshev fit of f on [0, R^2],
    rounded to the format."""
    poly = mp.chebyfit(f, [0, R * R], n)
    return [dt(float(c)) for c in reversed(poly)]


def polynomial_error(cs, cc):
    """Worst relative errors of r + r z S(z) and 1 - z/2 + z^2 C(z) with the
    rounded coefficients against sin and cos on |r| <= R (exact arithmetic)."""
    ws = wc = mp.mpf(0)
    for i in range(1, 4001):
        r = R * i / 4000
        z = r * r
        ps = sum(mp.mpf(float(c)) * z**k for k, c in enumerate(cs))
        pc = sum(mp.mpf(float(c)) * z**k for k, c in enumerate(cc))
        ws = max(ws, abs(r + r * z * ps - mp.sin(r)) / mp.sin(r))
        wc = max(wc, abs(1 - z / 2 + z * z * pc - mp.cos(r)) / mp.cos(r))
    return float(mp.log(ws, 2)), float(mp.log(wc, 2))


def round_bits(x, bits):
    """x rounded to nearest with `bits` significant bits."""
    with mp.workprec(bits):
        return +x


def split(bits, p):
    p1 = round_bits(PIO2, bits)
    p2 = round_bits(PIO2 - p1, bits)
    p3 = round_bits(PIO2 - p1 - p2, p)
    return p1, p2, p3


def neighbours(dt, x, n):
    """The n format numbers on each side of the one nearest x, and it."""
    f = dt(float(x))
    out = [f]
    lo = hi = f
    for _ in range(n):
        lo = np.nextafter(lo, dt(-np.inf))
        hi = np.nextafter(hi, dt(np.inf))
        out += [lo, hi]
    return out


def worst_case(dt, kmax):
    best = (mp.inf, 0, None)
    for k in range(1, kmax + 1):
        for f in neighbours(dt, k * PIO2, 1):
            d = abs(mp.mpf(float(f)) - k * PIO2)
            if d < best[0]:
                best = (d, k, f)
    return best


def main():
    out = {}
    for name, dt, p, bits, kbits, limit, n in FORMATS:
        kmax = int(limit * 2 / float(mp.pi)) + 1
        dist, k_worst, x_worst = worst_case(dt, kmax)
        out[name] = {"closest_to_multiple": {"k": k_worst, "x": float(x_worst), "log2_distance": float(mp.log(dist, 2))}}
        print(name, "closest k =", k_worst, "2^%.1f" % out[name]["closest_to_multiple"]["log2_distance"])
        if bits is not None:
            cs, cc = fit(s_of_z, n, dt), fit(c_of_z, n, dt)
            err_s, err_c = polynomial_error(cs, cc)
            p1, p2, p3 = split(bits, p)
            residual = PIO2 - p1 - p2 - p3
            assert kmax < 2**kbits and bits + 1 + kbits == p
            out[name].update({
                "pi_over_2": [float(v) for v in (p1, p2, p3)],
                "split_residual_log2": float(mp.log(abs(residual), 2)),
                "sin_coefficients": [float(c) for c in cs],
                "cos_coefficients": [float(c) for c in cc],
                "polynomial_error_log2": [err_s, err_c],
            })
            print("  P =", out[name]["pi_over_2"], "residual 2^%.1f" % out[name]["split_residual_log2"])
            print("  S =", [repr(float(c)) for c in cs], "\n  C =", [repr(float(c)) for c in cc],
                  "\n  polynomial error 2^%.1f (sin), 2^%.1f (cos)" % (err_s, err_c))
        args = set()
        for x in np.linspace(-limit, limit, 2001):
            args.add(dt(x))
        for k in range(-kmax, kmax + 1):
            m = 3 if abs(k) <= 16 else 0
            args.update(neighbours(dt, k * PIO2, m))
            args.update(neighbours(dt, (2 * k + 1) * mp.pi / 4, m))
        args.update(neighbours(dt, -x_worst, 0) + neighbours(dt, x_worst, 0))
        for e in range(-30, 0, 3):
            args.update([dt(2.0**e), dt(-(2.0**e)), dt(1.1 * 2.0**e)])
        args.update(neighbours(dt, limit, 2) + neighbours(dt, -limit, 2))
        args.add(dt(0.0))
        args = sorted(a for a in args if abs(a) <= limit)
        # Bit patterns, so that no decimal parser can move a value by an ulp.
        pattern = np.uint64 if dt is np.float64 else np.uint32
        points = []
        for a in args:
            x = mp.mpf(float(a))
            row = [a, dt(float(round_bits(mp.sin(x), p))), dt(float(round_bits(mp.cos(x), p)))]
            points.append([int(np.array(v, dt).view(pattern)) for v in row])
        out[name]["points"] = points
        print(" ", len(points), "points")
    path = ROOT / "data" / "trig" / "sincos.json"
    path.write_text(json.dumps(out, separators=(",", ":")) + "\n")
    print("wrote", path)


if __name__ == "__main__":
    main()
