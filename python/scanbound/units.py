"""Quantities with units, for those who want them: each function parses a text such as ``"80um"`` into
the SI float the rest of scanbound takes (the library's own parser, units.hpp). A bare number, an
unknown unit or a unit of another quantity raises :class:`scanbound.InputError`.

>>> from scanbound import units
>>> units.length("2.5mm"), units.velocity("30 mm/s"), units.frequency("160Hz")
(0.0025, 0.03, 160.0)
>>> round(units.length("80um") * 1e6, 12)
80.0
>>> units.parse("200mm/s^2", "acceleration")
0.2
>>> units.format(0.0481, "velocity")
'48.1 mm/s'
"""
from . import _scanbound as _sb

__all__ = ["parse", "format", "accepted", "length", "velocity", "acceleration", "jerk", "frequency", "time",
           "angle", "inertia", "rotational_stiffness", "linear_stiffness", "rotational_damping"]


def _quantity(q):
    return q if isinstance(q, _sb.Quantity) else getattr(_sb.Quantity, str(q).replace("-", "_"))


def parse(text, quantity, parameter="value"):
    """``text`` ("80um") as an SI float of ``quantity`` (a Quantity or its name, e.g. "length")."""
    return _sb.parse_quantity(text, _quantity(quantity), parameter)


def format(value, quantity, significant=4):  # noqa: A001 (the library's name)
    """An SI value as text with a unit chosen for its magnitude ("48.1 mm/s")."""
    return _sb.format_quantity(value, _quantity(quantity), significant)


def accepted(quantity):
    """The units accepted for ``quantity``, as text."""
    return _sb.accepted_units(_quantity(quantity))


def _make(name):
    def f(text, parameter=name):
        return parse(text, name, parameter)

    f.__name__ = name
    f.__doc__ = f"``text`` as a {name.replace('_', ' ')} in SI (units: {_sb.accepted_units(_quantity(name))})."
    return f


length = _make("length")
velocity = _make("velocity")
acceleration = _make("acceleration")
jerk = _make("jerk")
frequency = _make("frequency")
time = _make("time")
angle = _make("angle")
inertia = _make("inertia")
rotational_stiffness = _make("rotational_stiffness")
linear_stiffness = _make("linear_stiffness")
rotational_damping = _make("rotational_damping")
