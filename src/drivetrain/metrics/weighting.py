"""ISO 2631-1 frequency weighting Wd for horizontal whole-body vibration.

The weighting is the product of three analog stages (ISO 2631-1:1997, Annex A):

* band-limiting high-pass ``H_h(s) = s^2 / (s^2 + w1 s / Q1 + w1^2)``,
* band-limiting low-pass ``H_l(s) = w2^2 / (s^2 + w2 s / Q2 + w2^2)``,
* acceleration-velocity transition
  ``H_t(s) = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2)``.

Wd (x- and y-axis, seated) has f1 = 0.4 Hz, f2 = 100 Hz, Q1 = Q2 = 1/sqrt(2),
f3 = f4 = 2 Hz and Q4 = 0.63; it has no upward-step stage.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from numbers import Real

import numpy as np
from scipy import signal

from drivetrain.errors import ParameterError

__all__ = [
    "FrequencyWeighting",
    "WD_WEIGHTING",
    "weighting_analog_zpk",
    "weighting_response",
    "weighting_digital_sos",
    "weighted_acceleration",
]


def _check_positive(name: str, value: float) -> None:
    if not (isinstance(value, Real) and math.isfinite(value) and value > 0):
        raise ParameterError(f"{name} must be a finite number > 0, got {value!r}")


@dataclass(frozen=True)
class FrequencyWeighting:
    """Corner frequencies and quality factors of an ISO 2631-1 weighting.

    Parameters
    ----------
    high_pass_frequency : float
        Band-limiting high-pass corner f1 [Hz].
    low_pass_frequency : float
        Band-limiting low-pass corner f2 [Hz].
    band_limit_quality : float
        Quality factor Q1 = Q2 of both band-limiting stages [-].
    transition_zero_frequency : float
        Acceleration-velocity transition zero f3 [Hz].
    transition_pole_frequency : float
        Acceleration-velocity transition pole pair f4 [Hz].
    transition_quality : float
        Quality factor Q4 of the transition pole pair [-].
    """

    high_pass_frequency: float  # [Hz]
    low_pass_frequency: float  # [Hz]
    band_limit_quality: float  # [-]
    transition_zero_frequency: float  # [Hz]
    transition_pole_frequency: float  # [Hz]
    transition_quality: float  # [-]

    def __post_init__(self) -> None:
        for name in (
            "high_pass_frequency",
            "low_pass_frequency",
            "band_limit_quality",
            "transition_zero_frequency",
            "transition_pole_frequency",
            "transition_quality",
        ):
            _check_positive(name, getattr(self, name))
        if self.low_pass_frequency <= self.high_pass_frequency:
            raise ParameterError(
                f"low_pass_frequency must exceed high_pass_frequency "
                f"({self.high_pass_frequency!r} Hz), got {self.low_pass_frequency!r} Hz"
            )


#: ISO 2631-1 Wd: horizontal (x, y) vibration of seated persons.
WD_WEIGHTING = FrequencyWeighting(
    high_pass_frequency=0.4,
    low_pass_frequency=100.0,
    band_limit_quality=1.0 / math.sqrt(2.0),
    transition_zero_frequency=2.0,
    transition_pole_frequency=2.0,
    transition_quality=0.63,
)


def _quadratic_poles(omega: float, quality: float) -> np.ndarray:
    """Roots of s^2 + omega s / quality + omega^2 [rad/s]."""
    return np.roots([1.0, omega / quality, omega**2]).astype(complex)


def _zpk(omegas: tuple[float, float, float, float], weighting: FrequencyWeighting,
         include_low_pass: bool) -> tuple[np.ndarray, np.ndarray, float]:
    w1, w2, w3, w4 = omegas
    q = weighting.band_limit_quality
    # High-pass: two zeros at s = 0.
    zeros = [0.0, 0.0]
    poles = list(_quadratic_poles(w1, q))
    gain = 1.0
    if include_low_pass:
        poles += list(_quadratic_poles(w2, q))
        gain *= w2**2
    # Transition: (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2) = (w4^2/w3) (s + w3) / (...)
    zeros.append(-w3)
    poles += list(_quadratic_poles(w4, weighting.transition_quality))
    gain *= w4**2 / w3
    return np.asarray(zeros, dtype=complex), np.asarray(poles, dtype=complex), gain


def _omegas(weighting: FrequencyWeighting) -> tuple[float, float, float, float]:
    return tuple(
        2.0 * math.pi * f
        for f in (
            weighting.high_pass_frequency,
            weighting.low_pass_frequency,
            weighting.transition_zero_frequency,
            weighting.transition_pole_frequency,
        )
    )


def weighting_analog_zpk(
    weighting: FrequencyWeighting = WD_WEIGHTING,
) -> tuple[np.ndarray, np.ndarray, float]:
    """Zeros, poles [rad/s] and gain of the analog weighting H_h H_l H_t.

    Parameters
    ----------
    weighting : FrequencyWeighting, optional
        Weighting parameters; ISO 2631-1 Wd by default.

    Returns
    -------
    zeros, poles : numpy.ndarray
        Complex zeros and poles of W(s) [rad/s].
    gain : float
        Gain k in W(s) = k prod(s - z) / prod(s - p).
    """
    return _zpk(_omegas(weighting), weighting, include_low_pass=True)


def weighting_response(frequency, weighting: FrequencyWeighting = WD_WEIGHTING) -> np.ndarray:
    """Complex response W(j 2 pi f) of the analog weighting.

    Parameters
    ----------
    frequency : array_like
        Frequencies f [Hz].
    weighting : FrequencyWeighting, optional
        Weighting parameters; ISO 2631-1 Wd by default.

    Returns
    -------
    numpy.ndarray
        Complex weighting factor (modulus 1 at the reference plateau) [-].
    """
    zeros, poles, gain = weighting_analog_zpk(weighting)
    s = 2j * math.pi * np.asarray(frequency, dtype=float)
    num = np.prod(s[..., None] - zeros, axis=-1)
    den = np.prod(s[..., None] - poles, axis=-1)
    return gain * num / den


def weighting_digital_sos(
    sampling_rate: float, weighting: FrequencyWeighting = WD_WEIGHTING
) -> np.ndarray:
    """Digital weighting filter, bilinear transform of the analog stages.

    Parameters
    ----------
    sampling_rate : float
        Sampling rate fs [Hz].
    weighting : FrequencyWeighting, optional
        Weighting parameters; ISO 2631-1 Wd by default.

    Returns
    -------
    numpy.ndarray
        Second-order sections for :func:`scipy.signal.sosfilt`.

    Notes
    -----
    Every corner frequency is pre-warped, ``w' = 2 fs tan(w / (2 fs))``, so that
    the digital filter has its corners where the analog one has them. When the
    low-pass corner f2 is at or above the Nyquist frequency fs/2 the low-pass
    stage is left out: a record sampled that slowly holds no content above f2,
    and below f2 the stage is close to 1 (0.97 at f2/2).
    """
    _check_positive("sampling_rate", sampling_rate)
    nyquist = 0.5 * sampling_rate
    include_low_pass = weighting.low_pass_frequency < nyquist
    warped = []
    for omega in _omegas(weighting):
        if omega / (2.0 * sampling_rate) < 0.5 * math.pi:
            omega = 2.0 * sampling_rate * math.tan(omega / (2.0 * sampling_rate))
        warped.append(omega)
    for name, f in (
        ("high_pass_frequency", weighting.high_pass_frequency),
        ("transition_zero_frequency", weighting.transition_zero_frequency),
        ("transition_pole_frequency", weighting.transition_pole_frequency),
    ):
        if f >= nyquist:
            raise ParameterError(
                f"sampling_rate {sampling_rate!r} Hz is too low for the weighting: "
                f"{name} = {f!r} Hz must be below the Nyquist frequency; sample faster"
            )
    return _sos(tuple(warped), weighting, include_low_pass, float(sampling_rate)).copy()


@functools.lru_cache(maxsize=16)
def _sos(warped: tuple, weighting: FrequencyWeighting, include_low_pass: bool,
         sampling_rate: float) -> np.ndarray:
    # the filter design costs a metrics evaluation a fifth of its time; a study
    # evaluates one sampling rate over and over
    zeros, poles, gain = _zpk(warped, weighting, include_low_pass)
    zd, pd, kd = signal.bilinear_zpk(zeros, poles, gain, sampling_rate)
    return signal.zpk2sos(zd, pd, kd)


def weighted_acceleration(
    acceleration, sampling_rate: float, weighting: FrequencyWeighting = WD_WEIGHTING
) -> np.ndarray:
    """Frequency-weighted acceleration a_w of uniformly sampled records.

    Parameters
    ----------
    acceleration : array_like
        Acceleration [m/s^2], sampled uniformly along the last axis; the filter
        starts from rest at the first sample.
    sampling_rate : float
        Sampling rate fs [Hz].
    weighting : FrequencyWeighting, optional
        Weighting parameters; ISO 2631-1 Wd by default.

    Returns
    -------
    numpy.ndarray
        Weighted acceleration a_w [m/s^2], same shape as ``acceleration``.
    """
    sos = weighting_digital_sos(sampling_rate, weighting)
    return signal.sosfilt(sos, np.asarray(acceleration, dtype=float), axis=-1)
