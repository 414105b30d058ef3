"""
Force tables of the nonlinear model's elements: piecewise-linear characteristics.

A table is a pair of parameters, the abscissae (a spring's compression, a damper's velocity, a
stop's penetration) and the forces there. Between points the force is interpolated linearly;
beyond the ends it is extended along the end segments (a table is a characteristic, not a
clamp: an element pressed past its last point keeps its last stiffness). The compiled kernel
interpolates the same way (`nonlinear_kernel._table`); this module checks tables when the
parameters load, and gives the energy (`integral`) and the small-motion rate (`rate_at_zero`).
"""

import math
from typing import NamedTuple

import numpy as np


class TableError(ValueError):
    """A table that cannot be an element's characteristic (the message names the parameters)."""


class TableLengthError(TableError):
    """A table's two lists of different lengths: one of the pair was changed without the other."""


class TableRule(NamedTuple):
    """What a kind of table must satisfy, besides finite, strictly increasing abscissae."""

    through_origin: bool    # passes through (0, 0): the element's force at rest is its own
    starts_at_origin: bool  # its first point is (0, 0) (a stop, from its engagement)
    force_rises: bool       # force strictly increasing (a spring: stable everywhere)
    force_never_falls: bool  # force non-decreasing (a damper or a stop)


SPRING = TableRule(True, False, True, True)
DAMPER = TableRule(True, False, False, True)
STOP = TableRule(False, True, False, True)


class Table(NamedTuple):
    """A piecewise-linear force characteristic: abscissae x, forces f (N)."""

    x: np.ndarray
    f: np.ndarray

    @classmethod
    def of(cls, x, f) -> 'Table':
        """Make a table of two sequences (unchecked; see `check`)."""
        return cls(np.asarray(x, dtype=float), np.asarray(f, dtype=float))

    def __bool__(self) -> bool:
        return len(self.x) > 0

    def _segment(self, v):
        """Return the index of the segment that holds v (the end segments extend outwards)."""
        return np.clip(np.searchsorted(self.x, v, side='right') - 1, 0, len(self.x) - 2)

    def _slopes(self):
        return np.diff(self.f) / np.diff(self.x)

    def value(self, v):
        """Return the force at v (N)."""
        i = self._segment(v)
        return self.f[i] + self._slopes()[i] * (v - self.x[i])

    def _antiderivative(self, v):
        slopes = self._slopes()
        cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (self.f[:-1] + self.f[1:])
                                                      * np.diff(self.x))])
        i = self._segment(v)
        d = v - self.x[i]
        return cumulative[i] + self.f[i] * d + 0.5 * slopes[i] * d * d

    def integral(self, a, b) -> float:
        """Return the integral of the force from a to b (J for a length table, exact)."""
        return float(self._antiderivative(b) - self._antiderivative(a))

    def rate_at_zero(self) -> float:
        """
        Return the table's slope at 0: the mean of the two slopes if 0 is a breakpoint.

        It is the rate of the linear element that the table approaches in small motion (a
        damper with different bump and rebound: the mean of the two).
        """
        slopes = self._slopes()
        below, above = self._segment(-1e-300), self._segment(0.0)
        return float(0.5 * (slopes[below] + slopes[above]))


def check(x_name: str, x, f_name: str, f, rule: TableRule) -> Table:
    """Return the table of x and f, or raise TableError naming the parameters and values."""
    x, f = tuple(x), tuple(f)
    both = f'{x_name} = {list(x)} and {f_name} = {list(f)}'
    if len(x) != len(f):
        raise TableLengthError(f'{both}: the two lists must have the same length '
                               f'({len(x)} against {len(f)})')
    if not x:
        return Table.of((), ())
    if len(x) < 2:
        raise TableError(f'{both}: a table needs at least two points (or none: the linear '
                         'element)')
    if not all(math.isfinite(v) for v in x + f):
        raise TableError(f'{both}: every value must be finite')
    table = Table.of(x, f)
    if np.any(np.diff(table.x) <= 0.0):
        raise TableError(f'{x_name} = {list(x)}: must be strictly increasing')
    scale = max(float(np.abs(table.f).max()), 1.0)
    if rule.starts_at_origin and (x[0] != 0.0 or f[0] != 0.0):
        raise TableError(f'{both}: must start at (0, 0), where the element engages')
    if rule.through_origin:
        if not x[0] <= 0.0 <= x[-1]:
            raise TableError(f'{x_name} = {list(x)}: must span 0, the element at rest')
        if abs(float(table.value(0.0))) > 1e-9 * scale:
            raise TableError(f'{both}: must pass through (0, 0); the force at 0 is '
                             f'{float(table.value(0.0)):g} N')
    if rule.force_rises and np.any(np.diff(table.f) <= 0.0):
        raise TableError(f'{f_name} = {list(f)}: must rise strictly with {x_name} (a spring '
                         'whose force falls as it is compressed is unstable)')
    if rule.force_never_falls and np.any(np.diff(table.f) < 0.0):
        raise TableError(f'{f_name} = {list(f)}: must not fall as {x_name} rises')
    return table
