"""numpy's arithmetic, reproduced in numba-compiled code, so that a compiled twin of a numpy
computation gives its results bit for bit (``cell.air_kernel``; each rule is probed against
numpy at import, ``NUMPY_RULES_EXACT``, and tested in ``tests/test_numpy_rules.py``).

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
  returns its value; slope (x - x_j) + f_j, retried from the right if NaN);
- ``unit``: exp(i phi) as numpy's complex exp gives it for a purely imaginary argument (cos phi
  + i sin phi, libm's).

No fast-math anywhere: LLVM contracts nothing numpy does not. Compiled once and cached beside
the module (numba's ``cache=True``); the probe compiles (or loads) its row helpers at import.
The rules are numpy's on the CPUs and builds probed so far (x86-64 with FMA3, numpy 2.x); on
another, a rule that does not reproduce numpy is named in ``NUMPY_RULES_MISSED`` and
``cell.air_field.AirField.step`` then runs the numpy reference. Equal means equal values: a
zero's sign may differ (numpy's row sums start from +0.0 where a row is all -0.0), which no
later operation here can see but ``np.signbit`` can.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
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
def unit(phi: float) -> complex:
    """exp(i phi) (numpy's, for a purely imaginary argument: cos phi + i sin phi)."""
    return complex(np.cos(phi), np.sin(phi))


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


@njit(cache=True)
def _unit_row(phi: np.ndarray) -> np.ndarray:
    out = np.empty(phi.shape[0], dtype=np.complex128)
    for i in range(phi.shape[0]):
        out[i] = unit(phi[i])
    return out


@njit(cache=True)
def _interp_row(x: np.ndarray, xp: np.ndarray, fp: np.ndarray, left: float,
                right: float) -> np.ndarray:
    out = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        out[i] = interp(x[i], xp, fp, left, right)
    return out


@njit(cache=True)
def _prefix_sums(a: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """pairwise_sum(a[:n]) for n = 0..len(a), pairwise_sum_complex(z[:n]) for n = 0..len(z)."""
    real = np.empty(a.shape[0] + 1)
    for n in range(a.shape[0] + 1):
        real[n] = pairwise_sum(a[:n])
    cplx = np.empty(z.shape[0] + 1, dtype=np.complex128)
    for n in range(z.shape[0] + 1):
        cplx[n] = pairwise_sum_complex(z[:n])
    return real, cplx


def _equal(a: np.ndarray, b: np.ndarray) -> bool:
    """The same values, NaN where NaN (a zero's sign aside)."""
    return bool(np.array_equal(a, b, equal_nan=True))


def probe_factors(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The probe's complex factors (256 each, contiguous, parts over 8 decades)."""
    rng = np.random.default_rng(seed)
    a, b = (rng.standard_normal((2, 256)) * 10.0 ** rng.integers(-4, 4, (2, 256)) for _ in "ab")
    return a[0] + 1j * a[1], b[0] + 1j * b[1]


def probe_numpy_rules(seed: int = 0) -> tuple[bool, int, tuple[str, ...]]:
    """(whether numpy's complex product is fused here, the ``cabs`` mode of its complex
    absolute value, the names of the rules that do not reproduce numpy), from random numbers
    (``seed``) and the edge cases the kernel meets: knots hit exactly, flat runs, points out of
    range and NaN for ``interp``; every row length the kernel sums (0-128 real, 0-64 complex),
    as 1-D sums and as the reference's row sums of a (K, n) array."""
    a, b = probe_factors(seed)
    rng = np.random.default_rng(seed + 1)
    missed: list[str] = []
    fused = _equal(_cmul_row(a, b, True), a * b)
    if not fused and not _equal(_cmul_row(a, b, False), a * b):
        missed.append("cmul")
    mode = next((m for m in (2, 1, 0) if _equal(_cabs_row(a, m), np.abs(a))), -1)
    if mode < 0:
        missed.append("cabs")
        mode = 0
    phi = np.concatenate([rng.uniform(-40.0, 40.0, 512), [0.0, np.pi, -np.pi / 2, 1e-300]])
    if not _equal(_unit_row(phi), np.exp(1j * phi)):
        missed.append("unit")
    xp = np.sort(np.concatenate([rng.uniform(-1.0, 1.0, 20), [0.25, 0.25, 0.5]]))
    fp = np.asarray(rng.standard_normal(xp.shape[0]))
    fp[5:9] = fp[5]  # a flat run
    x = np.concatenate([rng.uniform(-1.5, 1.5, 400), xp, [np.nan, -np.inf, np.inf]])
    if not _equal(_interp_row(x, xp, fp, -7.0, 7.0), np.interp(x, xp, fp, -7.0, 7.0)):
        missed.append("interp")
    r = rng.standard_normal(128) * 10.0 ** rng.integers(-8, 8, 128)
    real, cplx = _prefix_sums(r, a[:64])
    sums_1d = [np.add.reduce(r[:n]) for n in range(129)]
    rows = [np.tile(r[:n], (3, 1)).sum(axis=1)[1] for n in range(129)]
    sums_c = [np.add.reduce(a[:n]) for n in range(65)]
    rows_c = [np.tile(a[:n], (3, 1)).sum(axis=1)[1] for n in range(65)]
    if not (_equal(real, np.array(sums_1d)) and _equal(real, np.array(rows))):
        missed.append("pairwise_sum")
    if not (_equal(cplx, np.array(sums_c)) and _equal(cplx, np.array(rows_c))):
        missed.append("pairwise_sum_complex")
    return fused, mode, tuple(missed)


NUMPY_FUSES_CMUL, NUMPY_CABS_MODE, NUMPY_RULES_MISSED = probe_numpy_rules()
"""numpy's complex product fuses its multiply-adds here; the rule of its complex absolute
value (``cabs``); the rules that do not reproduce numpy here (none on the machines probed)."""
NUMPY_RULES_EXACT = not NUMPY_RULES_MISSED
"""Every rule reproduces numpy here: the compiled kernel is numpy's bit for bit."""


def drop_stale_cache(module_file: Path, dependencies: Sequence[Path]) -> int:
    """Deletes numba's on-disk cache of ``module_file``'s functions (its ``__pycache__``'s
    ``<stem>.*.nbi`` / ``.nbc``) where any dependency's source is newer than it, and returns
    how many files went. numba keys a cached function on its own file's stamp only, so a
    kernel that inlines another module's functions (``cell.air_kernel`` inlines these rules)
    would keep running their old code after an edit. Not covered: a cache elsewhere
    (``NUMBA_CACHE_DIR``, or numba's user-wide one for a read-only install) and a process that
    imported the old rules and compiles after the edit; ``cell.air_field`` checks the kernel
    against the reference once per process for those. A file that cannot be read or removed
    is left alone (the cache then stays, and that check decides)."""
    cache = module_file.parent / "__pycache__"
    try:
        newest = max((d.stat().st_mtime for d in dependencies), default=-math.inf)
    except OSError:
        return 0
    gone = 0
    for f in (*cache.glob(f"{module_file.stem}.*.nbi"), *cache.glob(f"{module_file.stem}.*.nbc")):
        try:
            if f.stat().st_mtime < newest:
                f.unlink()
                gone += 1
        except OSError:  # another process dropped it first, or it is not ours to remove
            pass
    return gone
