"""Spectral (FFT) synthesis of stationary Gaussian records.

A record of ``n`` samples at ``dt`` is periodic with period ``T = n dt`` and carries the
frequencies ``f_k = k / T``, k = 1 … n/2 − 1 (the mean and the Nyquist term are left out, so
the variance of a record is exactly ``sum_k S(f_k) df`` for a random-phase synthesis: the
"band-limited integral" that statistical tests compare with, docs/verification.md item 21).
"""

from __future__ import annotations

import numpy as np

__all__ = ["record_length", "rfft_frequencies", "random_phases", "gaussian_coefficients", "synthesise"]


def record_length(duration: float, dt: float) -> int:
    """Samples in a record of ``duration`` [s] at ``dt`` [s] (validated; at least 4)."""
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"time step dt must be > 0 s; got {dt}")
    if not np.isfinite(duration) or duration < 4 * dt:
        raise ValueError(f"duration must be >= 4 dt = {4 * dt} s; got {duration}")
    return int(round(duration / dt))


def rfft_frequencies(n: int, dt: float):
    """Synthesised frequencies ``f_k = k / (n dt)`` for k = 1 … n//2 − 1, and ``df`` [Hz]."""
    if int(n) != n or n < 4:
        raise ValueError(f"number of samples must be an integer >= 4; got {n}")
    if not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"time step dt must be > 0 s; got {dt}")
    n = int(n)
    df = 1.0 / (n * dt)
    return np.arange(1, (n + 1) // 2) * df if n % 2 else np.arange(1, n // 2) * df, df


def random_phases(rng: np.random.Generator, shape) -> np.ndarray:
    """Unit-modulus complex numbers with independent uniform phases (complex128).

    The phases are drawn and rotated in float32 (phase resolution ~1e-7 rad), which halves the
    cost of the largest arrays; the result is still deterministic for a given generator.
    """
    a = rng.random(shape, dtype=np.float32) * np.float32(2.0 * np.pi)
    out = np.empty(a.shape, dtype=complex)
    out.real = np.cos(a)
    out.imag = np.sin(a)
    return out


def gaussian_coefficients(rng: np.random.Generator, shape) -> np.ndarray:
    """Independent circular complex Gaussian numbers with ``E|c|^2 = 1``."""
    return rng.standard_normal(tuple(shape) + (2,)).view(complex)[..., 0] * np.sqrt(0.5)


def synthesise(coefficients: np.ndarray, psd: np.ndarray, df: float, n: int) -> np.ndarray:
    """Time records from complex unit-variance coefficients and a one-sided PSD.

    Parameters
    ----------
    coefficients : complex array (nf, ...)
        ``E|c|^2 = 1`` per frequency (random phases, or correlated Gaussian numbers whose
        covariance is the coherence matrix).
    psd : array broadcastable to ``coefficients``
        One-sided PSD per hertz at the synthesised frequencies.
    df : float
        Frequency spacing [Hz].
    n : int
        Record length in samples.

    Returns
    -------
    float64 array (n, ...)
        Zero-mean records whose expected spectrum is ``psd``.
    """
    nf = coefficients.shape[0]
    spec = np.zeros((n // 2 + 1,) + coefficients.shape[1:], dtype=complex)
    # x(t) = sum_k Re(A_k exp(i w_k t)), E|A_k|^2 = 2 S df; irfft applies 2/n to bins 1..n/2-1
    spec[1 : nf + 1] = coefficients * np.sqrt(2.0 * psd * df) * (n / 2.0)
    return np.fft.irfft(spec, n=n, axis=0)
