"""
Static rollover thresholds of the nonlinear roll-plane model.

A quasi-static ramp of the lateral acceleration a_y (m/s^2, the d'Alembert load of a turn) gives
the acceleration at which the inner wheel first lifts, and the largest the vehicle can hold at all
(tip-over: past it there is no equilibrium, so the vehicle does not come back). A tilt table (the
platform's cross-slope ramped up: gravity g cos(phi) into the platform and g sin(phi) along it)
gives the tilt at which a wheel first lifts. A rigid vehicle lifts and tips at the same point, the
rigid-body bound: a_y / g = tan(phi) = (half track) / (height of the whole vehicle's cg); tyre and
suspension compliance let the cg move outward and lower both.
"""

import math
from typing import NamedTuple

import numpy as np
from scipy.optimize import root

from ..model.nonlinear import N_COORDINATES, NonlinearRollPlaneModel, ROLL_U
from ..model.parameters import VehicleParameters
from ..model.roll_plane import LATERAL_ACCELERATION, N_INPUTS


# Equilibria are solved to this residual, relative to the sprung weight (a stiff, near-rigid
# vehicle's solution is not better conditioned than that).
TOLERANCE = 1e-8


class RolloverThresholds(NamedTuple):
    """A vehicle's static rollover figures (positive a_y: a left turn, the right wheel outside)."""

    first_lift_m_per_s2: float   # the left (inner) wheel's load reaches zero
    tip_over_m_per_s2: float     # the largest a_y with an equilibrium
    tilt_lift_rad: float         # tilt-table angle at which the upper wheel lifts
    rigid_bound_m_per_s2: float  # g b / h_cg of the whole vehicle
    rigid_tilt_rad: float        # atan(b / h_cg)


def rigid_bound(params: VehicleParameters) -> float:
    """Return b / h_cg: the half tyre track over the whole vehicle's cg height."""
    p = params
    height = ((p.sprung_mass_kg * p.sprung_cg_height_m
               + p.unsprung_mass_kg * p.unsprung_cg_height_m)
              / (p.sprung_mass_kg + p.unsprung_mass_kg))
    return p.half_tyre_track_m / height


def _inputs(a_y):
    u = np.zeros(N_INPUTS)
    u[LATERAL_ACCELERATION] = a_y
    return u


def _continued(model, a_y, steps=40):
    """Return the state at rest under a_y, reached from rest in `steps` steps of a_y."""
    q = None
    for value in np.linspace(0.0, a_y, steps + 1)[1:]:
        q = model.static_coordinates(_inputs(value), guess=q, tolerance=TOLERANCE)
    return q


def _inner_load(model, a_y, guess=None):
    """Return the left tyre's load (N) at rest under a_y, and the state."""
    q = model.static_coordinates(_inputs(a_y), guess=guess, tolerance=TOLERANCE)
    x = np.concatenate([q, np.zeros(N_COORDINATES)])
    return float(model.forces(x, _inputs(a_y)).tyre_vertical[0]), q


def _last_with_load(load, start, step, limit, what):
    """
    Return the point where the inner wheel's load reaches zero, above `start`.

    `load(x, guess)` gives (load, state) at x, solved from `guess` (the state at the highest
    point below with both wheels loaded: continuation). Stepping up by `step` brackets the
    point, bisection takes it to round-off. Past it there is no equilibrium with both wheels on
    the road (the solver fails): that counts as no load.
    """
    state = {}

    def loaded(x):
        try:
            value, q = load(x, state.get('q'))
        except ArithmeticError:
            return False
        if value > 0.0:
            state['q'] = q
        return value > 0.0
    low = start
    while loaded(low + step):
        low += step
        if low > limit:
            raise ArithmeticError(f'no wheel lifts below {what}')
    high = low + step
    for _ in range(200):
        middle = 0.5 * (low + high)
        if middle in (low, high):
            break
        low, high = (middle, high) if loaded(middle) else (low, middle)
    return low


def first_lift(model: NonlinearRollPlaneModel) -> float:
    """Return the a_y (m/s^2, > 0) at which the left wheel's load first reaches zero."""
    g = model.params.gravity_m_per_s2
    return _last_with_load(lambda a_y, guess: _inner_load(model, a_y, guess), 0.0, 0.01 * g,
                           2.0 * g, '2 g')


def tip_over(model: NonlinearRollPlaneModel, lift_m_per_s2: float) -> float:
    """
    Return the largest a_y (m/s^2) with an equilibrium, on the one-wheel branch past `lift`.

    The branch is followed by the axle's roll (which grows monotonically once a wheel is up):
    for each roll the remaining coordinates and a_y are solved, and a_y's maximum is taken.
    """
    g = model.params.gravity_m_per_s2
    _, q = _inner_load(model, lift_m_per_s2, _continued(model, lift_m_per_s2))
    scale = model.params.sprung_mass_kg * g
    free = [i for i in range(N_COORDINATES) if i != ROLL_U]
    best, roll, step = lift_m_per_s2, q[ROLL_U], 2e-3
    z = np.concatenate([q[free], [lift_m_per_s2]])
    for _ in range(2000):
        roll += step   # a left turn lifts the axle's left end (positive roll)

        def residual(v, roll=roll):
            qq = np.empty(N_COORDINATES)
            qq[free], qq[ROLL_U] = v[:-1], roll
            x = np.concatenate([qq, np.zeros(N_COORDINATES)])
            return model.generalised_forces(x, _inputs(v[-1])) / scale

        solution = root(residual, z, method='hybr')
        if np.max(np.abs(residual(solution.x))) > TOLERANCE:
            break
        z = solution.x
        if z[-1] < best:
            return best
        best = z[-1]
    return best


def tilt_lift(params: VehicleParameters) -> float:
    """Return the tilt-table angle (rad) at which the upper wheel's load reaches zero."""
    g = params.gravity_m_per_s2

    def load(phi, guess):
        tilted = NonlinearRollPlaneModel(params.with_values(gravity_m_per_s2=g * math.cos(phi)))
        return _inner_load(tilted, g * math.sin(phi), guess)

    return _last_with_load(load, 0.0, math.radians(1.0), math.radians(80.0), '80 deg of tilt')


def thresholds(params: VehicleParameters) -> RolloverThresholds:
    """Return a vehicle's static rollover figures, a RolloverThresholds."""
    model = NonlinearRollPlaneModel(params)
    lift = first_lift(model)
    bound = rigid_bound(params)
    return RolloverThresholds(lift, tip_over(model, lift), tilt_lift(params),
                              params.gravity_m_per_s2 * bound, math.atan(bound))
