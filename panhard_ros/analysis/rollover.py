"""
Static rollover thresholds of the nonlinear roll-plane model.

A quasi-static ramp of the lateral acceleration a_y (m/s^2, the d'Alembert load of a turn) gives
the acceleration at which the inner wheel first lifts, and the largest the vehicle can hold at all
(tip-over: past it there is no equilibrium, so the vehicle does not come back). A tilt table (the
platform's cross-slope ramped up: gravity g cos(phi) into the platform and g sin(phi) along it)
gives the tilt at which a wheel first lifts. A rigid vehicle lifts and tips at the same point, the
rigid-body bound: a_y / g = tan(phi) = (half track) / (height of the whole vehicle's cg); tyre and
suspension compliance let the cg move outward and lower both.

Each figure is the solution of one square system, solved by Newton's method on residuals scaled
by the vehicle's weight, with the tyres' modes imposed, so that it stays conditioned however stiff
the vehicle (a thousand times stiffer tyres only make the Jacobian's entries larger):
- first lift: the equilibrium with both tyres on the road and the inner one's load zero, the
  lateral acceleration (or the tilt) an unknown beside the coordinates;
- tip-over: the one-wheel branch (inner tyre off the road) followed by the axle's roll, its
  largest lateral acceleration.
A system that Newton's method does not solve raises ArithmeticError saying so: a failed solve is
never taken for a threshold. The tyres' friction limit (vehicle.tyre_friction_coefficient) acts as
on a ramp from rest: the inner tyre's lateral force falls with its load and is zero when it lifts;
a vehicle whose outer tyre would have to pull beyond friction slides before it rolls, and the
figure raises ValueError saying so.
"""

import math
from typing import Callable, NamedTuple

import numpy as np

from ..physics import nonlinear_kernel as kernel
from ..physics.nonlinear import N_COORDINATES, NonlinearRollPlaneModel, ROLL_U
from ..physics.parameters import VehicleParameters
from ..physics.roll_plane import LATERAL_ACCELERATION, N_INPUTS

# A solution's residual, relative to the vehicle's weight (forces) and its weight times a metre
# (moments). Round-off alone leaves about k_max * eps * |q| / W: 2e-9 for tyres a million times
# stiffer than the bus's, 1e-8 for the three-axle truck's. The bound is the larger of TOLERANCE
# and ROUND_OFF_FACTOR times that floor (eps times the largest |d residual / d z| max(1, |z|)).
TOLERANCE = 1e-8
ROUND_OFF_FACTOR = 64.0
# Central differences of the scaled residual: this step, times max(1, |z|), or shorter where
# that moves the residual by more than JACOBIAN_RESIDUAL_CHANGE: a stiff vehicle's elements
# deflect by less than the step at rest (its tyres by 1e-7 m a million times stiffer than the
# truck's), and a step past a friction limit's or a contact's kink gives a Jacobian that
# converges only linearly, if at all.
JACOBIAN_STEP = 1e-7
JACOBIAN_RESIDUAL_CHANGE = 1e-6
MAX_NEWTON_STEPS = 60
# Tyre modes imposed (physics.nonlinear_kernel): both on the road (the inner one's load may go
# negative), the inner (left) one off it. The inner tyre's lateral force is limited by friction
# (it saturates as its load falls to zero); the outer one, which carries the vehicle, sticks: a
# vehicle whose outer tyre would slide first slides off the road before it lifts a wheel (a_y
# beyond mu g), which `_check_grip` reports.
BOTH_ON = (kernel.SATURATED, kernel.STICK)
INNER_OFF = (kernel.OFF, kernel.STICK)
# Both sticking: the load path's first points, far from the lift, which only give a guess.
BOTH_STICK = (kernel.STICK, kernel.STICK)
# The one-wheel branch is followed in steps of the axle's roll, then its maximum refined.
BRANCH_ROLL_STEP_RAD = 2e-3
BRANCH_MAX_STEPS = 2000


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


def _state(q):
    return np.concatenate([q, np.zeros(N_COORDINATES)])


def _weight(model) -> float:
    p = model.params
    return (p.sprung_mass_kg + p.unsprung_mass_kg) * p.gravity_m_per_s2


def newton(residual: Callable, z0, what: str) -> np.ndarray:
    """
    Solve residual(z) = 0 by Newton's method; return z, or raise ArithmeticError naming `what`.

    The residual is scaled to O(1) (TOLERANCE is its bound, or its round-off floor where that is
    larger), z to O(1) per unit of its entries.
    The Jacobian is by central differences; a backtracking line search keeps the residual falling;
    the iteration stops once the residual is within a thousandth of TOLERANCE or a step no longer
    changes z beyond its round-off.
    """
    z = np.array(z0, float)
    r = residual(z)
    norm = float(np.max(np.abs(r)))
    tolerance = TOLERANCE
    for _ in range(MAX_NEWTON_STEPS):
        if norm <= 1e-3 * tolerance:
            break
        jacobian = np.empty((len(r), len(z)))
        magnitudes = np.empty(len(z))   # |d residual / d z_i| max(1, |z_i|)
        for i in range(len(z)):
            h = JACOBIAN_STEP * max(1.0, abs(z[i]))
            jacobian[:, i] = _column(residual, z, i, h)
            change = float(np.max(np.abs(jacobian[:, i]))) * h
            if change > JACOBIAN_RESIDUAL_CHANGE:
                jacobian[:, i] = _column(residual, z, i, h * JACOBIAN_RESIDUAL_CHANGE / change)
            magnitudes[i] = float(np.max(np.abs(jacobian[:, i]))) * max(1.0, abs(z[i]))
        tolerance = max(TOLERANCE, ROUND_OFF_FACTOR * np.finfo(float).eps * magnitudes.max())
        try:
            step = np.linalg.solve(jacobian, -r)
        except np.linalg.LinAlgError as exc:
            raise ArithmeticError(f'{what}: singular Jacobian at residual {norm:.2e}') from exc
        scale = 1.0
        while True:
            trial = z + scale * step
            r_trial = residual(trial)
            norm_trial = float(np.max(np.abs(r_trial)))
            if norm_trial < norm or scale < 1e-6:
                break
            scale *= 0.5
        if norm_trial >= norm:
            break   # no progress left: at round-off, or stuck (the check below says which)
        moved = np.max(np.abs(trial - z) / (1.0 + np.abs(z)))
        z, r, norm = trial, r_trial, norm_trial
        if moved <= 8 * np.finfo(float).eps:
            break
    if not norm <= tolerance:
        raise ArithmeticError(f"{what}: Newton's method left a residual of {norm:.2e} of the "
                              f'weight (tolerance {tolerance:.3g})')
    return z


def _column(residual: Callable, z, i: int, h: float) -> np.ndarray:
    """Return d residual / d z_i by central differences of step h."""
    step = np.zeros(len(z))
    step[i] = h
    return (residual(z + step) - residual(z - step)) / (2.0 * h)


def _forces(model, q, a_y, mode):
    """Return the scaled residual of equilibrium: Q / W (N / N, N m / N m)."""
    return model.generalised_forces(_state(q), _inputs(a_y), mode=mode) / _weight(model)


def equilibrium(model: NonlinearRollPlaneModel, a_y: float, mode=BOTH_ON, guess=None):
    """Return q at rest under a_y with the tyres' modes imposed (ArithmeticError if none found)."""
    q0 = model.nominal_coordinates if guess is None else guess
    return newton(lambda q: _forces(model, q, a_y, mode), q0,
                  f'equilibrium at a_y = {a_y:.6g} m/s^2')


def _check_grip(model, q, a_y, mode, what: str):
    """Raise ValueError if the outer (sticking) tyre at rest in q pulls beyond friction."""
    mu = model.params.tyre_friction_coefficient
    if mu <= 0.0:
        return
    forces = model.forces(_state(q), _inputs(a_y), mode)
    lateral, load = forces.tyre_lateral[1], forces.tyre_vertical[1]
    if abs(lateral) > mu * load * (1.0 + 1e-9):
        raise ValueError(f'{what}: the outer tyre would slide first: {abs(lateral):.6g} N '
                         f'sideways on {load:.6g} N, beyond vehicle.tyre_friction_coefficient '
                         f'= {mu:g} (the vehicle slides off before it rolls)')


def _lift(at: Callable, start: float, probe: float, what: str):
    """
    Return (s, q): the point of a load path where the inner tyre's load is zero.

    `at(s)` gives (model, a_y) at the path's parameter s (a_y / g, or the tilt in rad). The loads
    at s = start and start + probe give, extrapolated to zero, the guess; then the coordinates and
    s are solved together, both tyres on the road.
    """
    points = []
    guess = None
    for s in (start, start + probe):
        model, a_y = at(s)
        guess = equilibrium(model, a_y, BOTH_STICK, guess=guess)
        points.append((s, guess, model.tyre_loads(_state(guess), _inputs(a_y), BOTH_STICK)[0]))
    (s0, q0, f0), (s1, q1, f1) = points
    if not f1 < f0:
        raise ArithmeticError(f'{what}: the inner load does not fall along the path '
                              f'({f0:.6g} N, then {f1:.6g} N)')
    fraction = f0 / (f0 - f1)
    z0 = np.concatenate([q0 + fraction * (q1 - q0), [s0 + fraction * (s1 - s0)]])

    def residual(z):
        model, a_y = at(z[-1])
        x, u = _state(z[:-1]), _inputs(a_y)
        weight = _weight(model)
        return np.concatenate([model.generalised_forces(x, u, mode=BOTH_ON) / weight,
                               model.tyre_loads(x, u, BOTH_ON)[:1] / weight])

    z = newton(residual, z0, what)
    model, a_y = at(z[-1])
    _check_grip(model, z[:-1], a_y, BOTH_ON, what)
    return float(z[-1]), z[:-1]


def first_lift_state(model: NonlinearRollPlaneModel):
    """Return (a_y, q): the lateral acceleration (m/s^2) of first lift and the state there."""
    g = model.params.gravity_m_per_s2
    s, q = _lift(lambda s: (model, s * g), 0.0, 0.05, 'first wheel lift')
    return s * g, q


def first_lift(model: NonlinearRollPlaneModel) -> float:
    """Return the a_y (m/s^2, > 0) at which the left wheel's load first reaches zero."""
    return first_lift_state(model)[0]


def tip_over(model: NonlinearRollPlaneModel) -> float:
    """
    Return the largest a_y (m/s^2) with an equilibrium: the one-wheel branch's maximum.

    The branch starts at first lift and is followed by the axle's roll, which grows
    monotonically once the wheel is up: at each roll the other coordinates and a_y are solved
    with the inner tyre off the road; the largest a_y is bracketed by the steps and refined by a
    golden-section search. A rigid vehicle's branch falls from its start: it tips where it lifts.
    """
    g = model.params.gravity_m_per_s2
    lift, q = first_lift_state(model)
    free = [i for i in range(N_COORDINATES) if i != ROLL_U]
    solved = {}

    def on_branch(roll, guess):
        """Solve the branch at an axle roll: (a_y / g, the free coordinates and a_y / g)."""
        def coordinates(z):
            qq = np.empty(N_COORDINATES)
            qq[free], qq[ROLL_U] = z[:-1], roll
            return qq
        what = f'one-wheel equilibrium at axle roll {roll:.6g} rad'
        z = newton(lambda z: _forces(model, coordinates(z), z[-1] * g, INNER_OFF), guess, what)
        _check_grip(model, coordinates(z), z[-1] * g, INNER_OFF, what)
        solved[roll] = z
        return z

    start = q[ROLL_U]
    rolls, values = [start], [lift / g]
    z = np.concatenate([q[free], [lift / g]])
    solved[start] = z
    for _ in range(BRANCH_MAX_STEPS):
        z = on_branch(rolls[-1] + BRANCH_ROLL_STEP_RAD, z)
        rolls.append(rolls[-1] + BRANCH_ROLL_STEP_RAD)
        values.append(z[-1])
        if values[-1] < values[-2]:
            break
    else:
        raise ArithmeticError(f'tip-over: a_y still rising {BRANCH_MAX_STEPS} roll steps past '
                              'first lift')
    best = int(np.argmax(values))
    low, high = rolls[max(best - 1, 0)], rolls[best + 1]

    def value(roll):
        nearest = min(solved, key=lambda r: abs(r - roll))
        return on_branch(roll, solved[nearest])[-1]

    return max(max(values), golden_maximum(value, low, high)) * g


def golden_maximum(value: Callable, low: float, high: float, width: float = 1e-9) -> float:
    """Return the largest value(r) a golden-section search finds in [low, high] (to `width`)."""
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = high - ratio * (high - low), low + ratio * (high - low)
    fa, fb = value(a), value(b)
    while high - low > width:
        if fa > fb:
            high, b, fb = b, a, fa
            a = high - ratio * (high - low)
            fa = value(a)
        else:
            low, a, fa = a, b, fb
            b = low + ratio * (high - low)
            fb = value(b)
    return max(fa, fb)


def tilt_lift(params: VehicleParameters) -> float:
    """Return the tilt-table angle (rad) at which the upper wheel's load reaches zero."""
    model = NonlinearRollPlaneModel(params)
    g = params.gravity_m_per_s2
    tilt, _ = _lift(lambda phi: (model.on_tilt_table(phi), g * math.sin(phi)), 0.0,
                    math.radians(3.0), 'tilt-table lift')
    return tilt


def thresholds(params: VehicleParameters) -> RolloverThresholds:
    """Return a vehicle's static rollover figures, a RolloverThresholds."""
    model = NonlinearRollPlaneModel(params)
    bound = rigid_bound(params)
    return RolloverThresholds(first_lift(model), tip_over(model), tilt_lift(params),
                              params.gravity_m_per_s2 * bound, math.atan(bound))
