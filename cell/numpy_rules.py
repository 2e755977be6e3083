"""numpy's arithmetic, reproduced in numba-compiled code, so that a compiled twin of a numpy
computation gives its results bit for bit (``cell.air_kernel``; tested against numpy itself in
``tests/test_air_kernel.py``).

- ``cmul``: numpy's complex product; on a CPU where its SIMD loop fuses the multiply-adds
  (x86-64 with FMA3, as here) re = fma(a_r, b_r, -(a_i b_i)), im = fma(a_r, b_i, a_i b_r),
  else the plain products (``NUMPY_FUSES_CMUL``, probed at import);
- ``cabs``: numpy's complex absolute value: with its SIMD loop sqrt(fma(r, r, 1)) max(|z_r|,
  |z_i|), r the smaller part over the larger (unfused without FMA; libm's hypot where numpy
  uses that: ``NUMPY_CABS_MODE``, probed);
- ``pairwise_sum``, ``pairwise_sum_complex``: ``np.add.reduce`` over a row (numpy's pairwise
  sum: 8 real or 4 complex accumulators, then the tail; rows of up to 128 real or 64 complex
  items, which is all the kernel sums);
- ``interp``: ``np.interp`` at one point (the last knot at or left of x; a knot hit exactly
  returns its value; slope (x - x_j) + f_j, retried from the right if NaN).

No fast-math anywhere: LLVM contracts nothing numpy does not. Compiled on first use and cached
beside the module (numba's ``cache=True``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import cast

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic


def _fma_intrinsic(typingctx, x, y, z):
    """x y + z rounded once (LLVM's llvm.fma.f64)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen


fma = cast(Callable[[float, float, float], float], intrinsic(_fma_intrinsic))
"""fma(x, y, z) in compiled code."""


@njit(inline="always", cache=True)
def cmul(ar: float, ai: float, br: float, bi: float, fused: bool) -> complex:
    """(ar + i ai)(br + i bi) as numpy computes it (``fused``: its FMA loop)."""
    if fused:
        return complex(fma(ar, br, -(ai * bi)), fma(ar, bi, ai * br))
    return complex(ar * br - ai * bi, ar * bi + ai * br)


@njit(cache=True)
def cabs(re: float, im: float, mode: int) -> float:
    """|re + i im| as numpy computes it: mode 2, its SIMD loop with FMA, sqrt(fma(r, r, 1)) x
    the larger part (r: the smaller over the larger); 1, the same unfused; 0, libm's hypot."""
    if mode == 0:
        return math.hypot(re, im)
    re, im = abs(re), abs(im)
    if math.inf in (re, im):
        return math.inf
    if math.isnan(re) or math.isnan(im):
        return math.nan
    larger, smaller = max(re, im), min(im, re)
    if larger == 0.0:
        return 0.0
    ratio = smaller / larger
    if mode == 2:
        return math.sqrt(fma(ratio, ratio, 1.0)) * larger
    return math.sqrt(ratio * ratio + 1.0) * larger


@njit(cache=True)
def _cmul_row(a: np.ndarray, b: np.ndarray, fused: bool) -> np.ndarray:
    out = np.empty(a.shape[0], dtype=np.complex128)
    for i in range(a.shape[0]):
        out[i] = cmul(a[i].real, a[i].imag, b[i].real, b[i].imag, fused)
    return out


@njit(cache=True)
def _cabs_row(z: np.ndarray, mode: int) -> np.ndarray:
    out = np.empty(z.shape[0])
    for i in range(z.shape[0]):
        out[i] = cabs(z[i].real, z[i].imag, mode)
    return out


def _numpy_complex_rules() -> tuple[bool, int]:
    """(whether numpy's complex product is fused here, the ``cabs`` mode of its complex
    absolute value), probed on random numbers: the first rule that reproduces numpy on all
    of them (mode 0 if none does: then the kernel is numpy's only to rounding)."""
    rng = np.random.default_rng(0)
    a = rng.standard_normal(256) + 1j * rng.standard_normal(256)
    b = rng.standard_normal(256) + 1j * rng.standard_normal(256)
    fused = bool(np.array_equal(_cmul_row(a, b, True), a * b))
    mode = next((m for m in (2, 1, 0) if np.array_equal(_cabs_row(a, m), np.abs(a))), 0)
    return fused, mode


NUMPY_FUSES_CMUL, NUMPY_CABS_MODE = _numpy_complex_rules()
"""numpy's complex product fuses its multiply-adds here, and the rule of its complex absolute
value (``cabs``): compiled twins follow both."""


@njit(cache=True)
def _pairwise_part(a: np.ndarray, lo: int, n: int) -> float:
    """numpy's pairwise sum of a[lo:lo + n], n <= 128 (its ``pairwise_sum``: 8 accumulators;
    numpy halves longer rows, which the kernel's callers never pass: ``MAX_LINKS``)."""
    if n < 8:
        res = -0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    if n <= 128:
        r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
        r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
        i = 8
        while i < n - (n % 8):
            r0 += a[lo + i]
            r1 += a[lo + i + 1]
            r2 += a[lo + i + 2]
            r3 += a[lo + i + 3]
            r4 += a[lo + i + 4]
            r5 += a[lo + i + 5]
            r6 += a[lo + i + 6]
            r7 += a[lo + i + 7]
            i += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            res += a[lo + i]
            i += 1
        return res
    raise ValueError("pairwise sums of more than 128 items are not compiled")


@njit(cache=True)
def pairwise_sum(a: np.ndarray) -> float:
    """numpy's sum of a real row."""
    return _pairwise_part(a, 0, a.shape[0])


@njit(cache=True)
def _pairwise_complex_part(z: np.ndarray, lo: int, n: int) -> tuple[float, float]:
    """numpy's pairwise sum of the complex z[lo:lo + n], n <= 64 (its ``pairwise_sum`` over
    the 2 n floats: 4 complex accumulators; numpy halves longer rows: ``MAX_LINKS``)."""
    if n < 4:
        rr = -0.0
        ri = -0.0
        for i in range(lo, lo + n):
            rr += z[i].real
            ri += z[i].imag
        return rr, ri
    if n <= 64:
        a0, b0, a1, b1 = z[lo].real, z[lo].imag, z[lo + 1].real, z[lo + 1].imag
        a2, b2, a3, b3 = z[lo + 2].real, z[lo + 2].imag, z[lo + 3].real, z[lo + 3].imag
        i = 4
        while i < n - (n % 4):
            a0 += z[lo + i].real
            b0 += z[lo + i].imag
            a1 += z[lo + i + 1].real
            b1 += z[lo + i + 1].imag
            a2 += z[lo + i + 2].real
            b2 += z[lo + i + 2].imag
            a3 += z[lo + i + 3].real
            b3 += z[lo + i + 3].imag
            i += 4
        rr = (a0 + a1) + (a2 + a3)
        ri = (b0 + b1) + (b2 + b3)
        while i < n:
            rr += z[lo + i].real
            ri += z[lo + i].imag
            i += 1
        return rr, ri
    raise ValueError("pairwise sums of more than 64 complex items are not compiled")


@njit(cache=True)
def pairwise_sum_complex(z: np.ndarray) -> complex:
    """numpy's sum of a complex row."""
    rr, ri = _pairwise_complex_part(z, 0, z.shape[0])
    return complex(rr, ri)


@njit(cache=True)
def interp(x: float, xp: np.ndarray, fp: np.ndarray, left: float, right: float) -> float:
    """np.interp at one point (xp non-decreasing)."""
    n = xp.shape[0]
    if math.isnan(x):
        return x
    if x > xp[n - 1]:
        return right
    if x < xp[0]:
        return left
    lo, hi = 0, n
    while lo < hi:  # the last knot at or left of x
        mid = (lo + hi) >> 1
        if x >= xp[mid]:
            lo = mid + 1
        else:
            hi = mid
    j = lo - 1
    if j == n - 1 or xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    r = slope * (x - xp[j]) + fp[j]
    if math.isnan(r):
        r = slope * (x - xp[j + 1]) + fp[j + 1]
        if math.isnan(r) and fp[j] == fp[j + 1]:
            r = fp[j]
    return r
