"""Elementary functions as polynomials that vectorize: log, sin/cos and exp in float64 and
float32, and a fused multiply-add both build on.

A libm call in a loop over realizations is a scalar call per element (numba from PyPI has no
SVML): it stops vectorization (docs/performance-history.md). These are the
building blocks of the random numbers of the equilibrium kernel's correlated fields
(:mod:`pipeline.equilibrium.fields`); each is checked against numpy in the tests
(tests/test_fields.py).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

_jit = numba.njit(inline="always", cache=True, nogil=True, error_model="numpy")


@intrinsic
def fma(typingctx, a, b, c):
    """a b + c rounded once (llvm.fma). The loops here are compiled without FMA contraction:
    contraction let the vector body and the scalar remainder of a loop round differently
    (a realization depended on its block's size); explicit FMAs are the same instruction in
    both, and as fast as the contracted build."""
    if not all(isinstance(x, types.Float) for x in (a, b, c)):
        return None
    single = all(x == types.float32 for x in (a, b, c))  # float32 only if all three are
    ty = types.float32 if single else types.float64

    def codegen(context, builder, signature, args):
        ft = ir.FloatType() if single else ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [ft], ir.FunctionType(ft, [ft] * 3))
        return builder.call(fn, [builder.fpext(x, ft) if x.type != ft else x for x in args])

    return ty(ty, ty, ty), codegen


def _pow2_intrinsic(width: int):
    """An intrinsic 2^n as a float of ``width`` bits (32: n in [-126, 127]; 64: n in
    [-1022, 1023]) for an integer n, by building its exponent bits."""
    bias, shift = (127, 23) if width == 32 else (1023, 52)
    fty = types.float32 if width == 32 else types.float64

    @intrinsic
    def pow2(typingctx, n):
        if not isinstance(n, types.Integer):
            return None

        def codegen(context, builder, signature, args):
            it = ir.IntType(width)
            v = args[0]
            if v.type.width > width:
                v = builder.trunc(v, it)
            elif v.type.width < width:
                v = builder.sext(v, it)
            bits = builder.shl(builder.add(v, ir.Constant(it, bias)), ir.Constant(it, shift))
            return builder.bitcast(bits, ir.FloatType() if width == 32 else ir.DoubleType())

        return fty(n), codegen

    return pow2


pow2_f32 = _pow2_intrinsic(32)
pow2_f64 = _pow2_intrinsic(64)


LN2 = 0.6931471805599453
SQRT_HALF = 0.7071067811865476
_EXP = tuple(1.0 / math.factorial(j) for j in range(8))
# Near-minimax polynomials in x^2 (Chebyshev interpolants, mpmath.chebyfit at 40 digits;
# docs/accuracy.md, "Elementary functions"), each below half an ulp of its value on its
# interval, so that log and sin/cos stay correct to rounding with fewer terms than a Taylor
# series:
# atanh t / t for t^2 <= ((sqrt 2 - 1) / (sqrt 2 + 1))^2, 8 terms (error 1.2e-18);
_ATANH = (1.0, 0.33333333333333826, 0.1999999999965117, 0.1428571438032084,
          0.11111098528363024, 0.09091815840114664, 0.07656264074182095,
          0.07404855180327638)  # fmt: skip
# sin x / x and cos x for x^2 <= (pi/4)^2, 7 terms each (3.1e-18, 4.7e-17)
_SIN = (1.0, -0.16666666666666616, 0.008333333333320363, -0.000198412698286503,
        2.755731337640013e-06, -2.5050716974102745e-08, 1.5894736651849094e-10)  # fmt: skip
_COS = (1.0, -0.4999999999999925, 0.041666666666472306, -0.0013888888869978658,
        2.4801578538562985e-05, -2.755523388484742e-07, 2.0630454379662294e-09)  # fmt: skip


# a float and the integer of its width, each the other's bits
_TWIN = {types.float64: types.int64, types.int64: types.float64,
         types.float32: types.int32, types.int32: types.float32}  # fmt: skip


@intrinsic
def _bitcast(typingctx, x):
    """The bits of a float64 (float32) as an int64 (int32), or the float of such bits."""
    if x not in _TWIN:
        return None
    ty = _TWIN[x]

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], context.get_value_type(ty))

    return ty(x), codegen


SQRT2 = 1.4142135623730951  # 2 SQRT_HALF exactly


@_jit
def scale_unit(u):
    """(v, k) with u = v 2^-k, v in [sqrt(1/2), sqrt 2), for a normal float64 u in (0, 1]:
    exact, from the exponent and mantissa bits (the first step of :func:`log_unit`).

    The same (v, k) as scaling by powers of two until v lands in the interval (seven
    compare-and-multiply steps, slower: docs/fields.md), since a float's mantissa and
    exponent are unique."""
    b = _bitcast(u)
    m = _bitcast((b & 0xFFFFFFFFFFFFF) | 0x3FF0000000000000)  # [1, 2)
    big = m >= SQRT2
    v = m * (0.5 if big else 1.0)
    return v, -(np.float64(np.int32((b >> 52) - 1023)) + (1.0 if big else 0.0))


@_jit
def scale_unit32(u):
    """:func:`scale_unit` of a normal float32 u in (0, 1], in float32."""
    b = _bitcast(u)
    # numba widens int32 arithmetic to int64: the bits cast back to int32 explicitly
    m = _bitcast(np.int32((b & 0x7FFFFF) | 0x3F800000))
    big = m >= F32(SQRT2)
    v = m * (F32(0.5) if big else F32(1.0))
    return v, -(F32((b >> 23) - 127) + (F32(1.0) if big else F32(0.0)))


@_jit
def log_unit(u):
    """log u for u in [2^-63, 1], by exact scaling into [sqrt(1/2), sqrt 2) and
    2 atanh((u - 1)/(u + 1)) (:data:`_ATANH`)."""
    u, k = scale_unit(u)
    t = (u - 1.0) / (u + 1.0)
    t2 = t * t
    c = _ATANH  # unrolled: a tuple indexed by a loop variable is a call per element
    p = c[7]
    p = fma(p, t2, c[6])
    p = fma(p, t2, c[5])
    p = fma(p, t2, c[4])
    p = fma(p, t2, c[3])
    p = fma(p, t2, c[2])
    p = fma(p, t2, c[1])
    p = fma(p, t2, c[0])
    return 2.0 * t * p - k * LN2


@_jit
def sincos_2pi(v):
    """(sin 2 pi v, cos 2 pi v) for |v| <= 1/2: polynomials at a quarter of the angle
    (|x| <= pi/4; :data:`_SIN`, :data:`_COS`), then the double-angle formulas twice."""
    x = 1.5707963267948966 * v
    x2 = x * x
    s, c = _SIN, _COS
    sn = s[6]
    sn = fma(sn, x2, s[5])
    sn = fma(sn, x2, s[4])
    sn = fma(sn, x2, s[3])
    sn = fma(sn, x2, s[2])
    sn = fma(sn, x2, s[1])
    sn = fma(sn, x2, s[0]) * x
    cs = c[6]
    cs = fma(cs, x2, c[5])
    cs = fma(cs, x2, c[4])
    cs = fma(cs, x2, c[3])
    cs = fma(cs, x2, c[2])
    cs = fma(cs, x2, c[1])
    cs = fma(cs, x2, c[0])
    sn, cs = 2.0 * sn * cs, (cs - sn) * (cs + sn)
    return 2.0 * sn * cs, (cs - sn) * (cs + sn)


# Cody-Waite split of ln 2: LN2_HI has 33 significant bits, so n LN2_HI is exact for
# |n| < 2^20
_LN2_HI, _LN2_LO, _LOG2E = 0.6931471803691238, 1.9082149292705877e-10, 1.4426950408889634


@_jit
def exp_neg(x):
    """exp x for x in [-700, 0], to 1e-8 relative: x = n ln 2 + r, |r| <= ln2/2
    (Cody-Waite), Taylor of degree 7 for exp r (truncation r^8/8! < 5.6e-9 relative), 2^n from
    its exponent bits. That accuracy is what Phi of the fields needs (docs/accuracy.md,
    "Elementary functions"). n goes through int32, which converts in vector registers on AVX2
    (int64 needs AVX-512)."""
    n = np.floor(fma(x, _LOG2E, 0.5))
    r = fma(n, -_LN2_LO, fma(n, -_LN2_HI, x))
    c = _EXP
    r2 = r * r
    b0 = fma(fma(c[3], r, c[2]), r2, fma(c[1], r, c[0]))
    b1 = fma(fma(c[7], r, c[6]), r2, fma(c[5], r, c[4]))
    return fma(b1, r2 * r2, b0) * pow2_f64(np.int32(n))


F32 = np.float32
_ATANH32 = tuple(F32(1.0 / (2 * j + 1)) for j in range(5))  # truncation t^10/11 < 3e-9
_SIN32 = tuple(F32((-1.0) ** j / math.factorial(2 * j + 1)) for j in range(7))  # x^15: 6e-10
_COS32 = tuple(F32((-1.0) ** j / math.factorial(2 * j)) for j in range(8))  # x^16: 7e-11
# Cephes expf on |r| <= ln2/2 (about 1 ulp); Cody-Waite split of ln 2
_EXP32 = tuple(
    F32(c)
    for c in (
        5.0000001201e-1,
        1.6666665459e-1,
        4.1665795894e-2,
        8.3334519073e-3,
        1.3981999507e-3,
        1.9875691500e-4,
    )
)
_LN2_HI32, _LN2_LO32, _LOG2E32 = F32(0.693359375), F32(-2.12194440e-4), F32(1.4426950408889634)
ONE32, HALF32, TWO32 = F32(1.0), F32(0.5), F32(2.0)
SQRT_HALF32, _LN2_32 = F32(SQRT_HALF), F32(LN2)


@_jit
def log_unit32(u):
    """log u for float32 u in [2^-33, 1]: the scaling of :func:`log_unit`, five atanh terms."""
    u, k = scale_unit32(u)
    t = (u - ONE32) / (u + ONE32)
    t2 = t * t
    c = _ATANH32
    p = fma(fma(fma(fma(c[4], t2, c[3]), t2, c[2]), t2, c[1]), t2, c[0])
    return TWO32 * t * p - k * _LN2_32


@_jit
def sincos_2pi32(v):
    """(sin 2 pi v, cos 2 pi v) in float32 for |v| <= 1/2: Taylor polynomials at half the
    angle (|x| <= pi/2; truncation below 1e-9), then the double-angle formulas once."""
    x = F32(3.141592653589793) * v
    x2 = x * x
    s, c = _SIN32, _COS32
    sn = fma(
        fma(fma(fma(fma(fma(s[6], x2, s[5]), x2, s[4]), x2, s[3]), x2, s[2]), x2, s[1]), x2, s[0]
    )
    cs = fma(
        fma(
            fma(fma(fma(fma(fma(c[7], x2, c[6]), x2, c[5]), x2, c[4]), x2, c[3]), x2, c[2]),
            x2,
            c[1],
        ),
        x2,
        c[0],
    )
    sn = sn * x
    return TWO32 * sn * cs, (cs - sn) * (cs + sn)


@_jit
def exp32(x):
    """exp x in float32 for x in [-87, 0]: x = n ln 2 + r, |r| <= ln2/2 (Cody-Waite), Cephes'
    polynomial for exp r, 2^n from its exponent bits."""
    n = np.floor(fma(x, _LOG2E32, HALF32))
    r = fma(n, -_LN2_LO32, fma(n, -_LN2_HI32, x))
    c = _EXP32
    p = fma(fma(fma(fma(fma(c[5], r, c[4]), r, c[3]), r, c[2]), r, c[1]), r, c[0])
    e = fma(p, r * r, r) + ONE32
    return e * pow2_f32(np.int32(n))
