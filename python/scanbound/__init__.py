"""scanbound: dynamic deviation of contact scanning probes and the fastest scan within a tolerance.

The C++ library itself, from Python (docs/python.md). Everything is SI (m, s, m/s, rad/s; Hz only where a
name says ``_hz``); :mod:`scanbound.units` parses "80um" for those who want units. Arrays go in and come
out as NumPy arrays without element-wise copies. Invalid input raises :class:`InputError` (a
``ValueError``) with the library's message; expected numerical outcomes (infeasible, too few cycles) are a
``status`` in the result. Results have named attributes and unpack as tuples, like python-control's
responses (``t, z_m = scanbound.simulate(...)``).

>>> import scanbound
>>> probe = scanbound.builtin_probe("paper-table1")
>>> r = scanbound.simulate(probe, scanbound.parse_surface_spec("paper-sine"), scanbound.uniform_motion(0.03))
>>> t, z_m = r
>>> r.e.shape == t.shape
True
"""
from . import _scanbound
from ._scanbound import *  # noqa: F401,F403
from ._scanbound import InputError, __version__  # noqa: F401
from . import units  # noqa: F401

import numpy as _np


class FrequencyResponse:
    """H(j omega) of a probe at the angular frequencies omega [rad/s], as python-control's
    FrequencyResponseData: attributes ``omega`` [rad/s], ``response`` (complex), ``magnitude`` [1],
    ``phase`` [rad]; unpacks as ``magnitude, phase, omega = response``.
    """

    def __init__(self, omega, response):
        self.omega = omega
        self.response = response
        self.magnitude = _np.abs(response)
        self.phase = _np.angle(response)

    def __iter__(self):
        return iter((self.magnitude, self.phase, self.omega))

    def __repr__(self):
        return f"<scanbound.FrequencyResponse {self.omega.size} frequencies>"


def frequency_response(probe, omega):
    """The normalised frequency response H(j omega) of indicated to true height at omega [rad/s].

    ``omega`` is read in place when it is a C-contiguous float64 array (otherwise converted once).

    >>> import numpy as np, scanbound
    >>> p = scanbound.probe_from_modal(160, 0.02)
    >>> mag, phase, omega = scanbound.frequency_response(p, np.array([0.0, p.natural_frequency_rad_s]))
    >>> np.round(mag, 6).tolist(), round(float(phase[1]), 6)
    ([1.0, 25.0], -1.570796)
    """
    omega = _np.asarray(omega, dtype=float)
    return FrequencyResponse(omega, _scanbound._frequency_response(probe, omega))


__all__ = [n for n in dir(_scanbound) if not n.startswith("_")] + ["FrequencyResponse", "frequency_response", "units"]
