"""
A rollover warning that looks ahead: the load transfer a linear model predicts over a horizon.

Today's LTR says how close a wheel is to lifting now; the preview says when it will lift if the
driver keeps doing what they do. From the state x and the inputs u of a tick, the inputs held or
extrapolated at a rate du (u(t + tau) = u + tau du), the model is run ahead in closed form: the
first-order-hold discretisation is exact for inputs linear in time, so at the preview's points
tau_j = j h (h = horizon / points) the states are x_j = P_j x + Q_j u + R_j du + s_j, with

    P_j+1 = Ad P_j,  Q_j+1 = Ad Q_j + B0 + B1,  R_j+1 = Ad R_j + h (j B0 + (j + 1) B1),
    s_j+1 = Ad s_j + c    (P_0 = I, Q_0 = R_0 = s_0 = 0),

and every wheel's vertical tyre force there is one product of the stacked maps with
[x, u, du, 1]: (points + 1) x wheels x (states + 2 inputs + 1) multiply-adds a tick (14 000 for
the three-axle truck at 40 points), whatever the horizon. A wheel lifts where its force first
reaches zero (`metrics.off_road`, the one lift-off rule), the time interpolated linearly between
the two points around it; each axle's predicted LTR is the largest |LTR| it reaches over the
horizon, with its sign (`load_transfer_ratio`, the one LTR).

It is exact for the linear model under inputs that are linear in time over the horizon (a ramp,
a steady turn): there the predicted time to lift is the linear model's own, to the interpolation
between points. A lane change is not linear in time, and the nonlinear model does not pull on
its tyres: how far ahead the prediction holds there is measured, not assumed.
"""

import math
import numbers
from typing import NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .metrics import off_road
from ..physics.roll_plane import load_transfer_ratio
from ..physics.system import LinearSystem

TYRE_SIDES = ('tyre_left', 'tyre_right')


class Preview(NamedTuple):
    """What the preview predicts from one state (times in s from the state's time)."""

    time_s: np.ndarray               # the preview's points, 0 .. horizon (points + 1)
    tyre_force_n: np.ndarray         # (points + 1, wheels): every wheel's vertical tyre force
    predicted_ltr: Tuple[float, ...]  # per axle: the largest |LTR| over the horizon, signed
    time_to_lift_s: float            # first wheel's lift (0: off the road now; inf: none)
    first_wheel: Optional[str]       # the wheel that lifts first (None: none does)


def wheel_pairs(output_names: Sequence[str]) -> Tuple[Tuple[str, int, int], ...]:
    """
    Return each axle's (name, left tyre's output index, right tyre's) from a model's outputs.

    A roll plane's tyres are `tyre_left` / `tyre_right` (its axle named ''); a full vehicle's
    `<axle>_tyre_left` / `<axle>_tyre_right`.
    """
    names = list(output_names)
    pairs = []
    for i, name in enumerate(names):
        if name == TYRE_SIDES[0] or name.endswith('_' + TYRE_SIDES[0]):
            axle = name[:-len(TYRE_SIDES[0])].rstrip('_')
            right = name[:-len(TYRE_SIDES[0])] + TYRE_SIDES[1]
            if right not in names:
                raise ValueError(f'output {name!r} has no {right!r} beside it')
            pairs.append((axle, i, names.index(right)))
    if not pairs:
        raise ValueError('the model has no tyre outputs (tyre_left, tyre_right): no preview')
    return tuple(pairs)


def tyre_columns(output_names: Sequence[str]):
    """
    Return (`wheel_pairs`, the wheels' names, each wheel's output index), left then right.

    A roll plane's wheels are `tyre_left` / `tyre_right`; a full vehicle's `<axle>_tyre_left`.
    """
    axles = wheel_pairs(output_names)
    wheels = tuple((f'{axle}_{side}' if axle else side) for axle, _, _ in axles
                   for side in TYRE_SIDES)
    return axles, wheels, [i for _, left, right in axles for i in (left, right)]


def _check_settings(horizon_s, points):
    """Raise ValueError unless the horizon is positive and finite and points an integer >= 1."""
    if not (isinstance(horizon_s, numbers.Real) and math.isfinite(horizon_s) and horizon_s > 0):
        raise ValueError(f'horizon_s = {horizon_s!r}: must be positive and finite')
    if not (isinstance(points, numbers.Integral) and not isinstance(points, bool)
            and points >= 1):
        raise ValueError(f'points = {points!r}: must be an integer >= 1')


def predicted_ltr(forces) -> Tuple[float, ...]:
    """Return each axle's largest |LTR| over rows of tyre forces (left, right per axle), signed."""
    ltr = load_transfer_ratio(forces[:, 0::2], forces[:, 1::2])
    peak = np.argmax(np.abs(ltr), axis=0)
    return tuple(float(ltr[k, i]) for i, k in enumerate(peak))


def first_off_road(forces):
    """Return (off, j): each row's wheels off the road (`off_road`) and the first such row."""
    off = off_road(forces)
    lifted = np.flatnonzero(off.any(axis=1))
    return off, (int(lifted[0]) if len(lifted) else None)


class RolloverPreview:
    """
    The tyre loads, LTR and time to wheel lift a linear model predicts over `horizon_s`.

    Parameters
    ----------
    system : LinearSystem
        The model's state space and outputs (`RollPlaneModel.system`, `FullVehicleModel.system`).
    horizon_s : float
        How far ahead the model is run (s, > 0).
    points : int
        Preview points over the horizon (>= 1): the time to lift is interpolated between them.

    Examples
    --------
    >>> import numpy as np
    >>> import panhard_ros
    >>> from panhard_ros.analysis.rollover_preview import RolloverPreview
    >>> from panhard_ros.physics.roll_plane import RollPlaneModel
    >>> bus = panhard_ros.load_vehicle('highway_bus')
    >>> model = RollPlaneModel(bus.parameters, bus.options)
    >>> preview = RolloverPreview(model.system, horizon_s=6.0, points=600)
    >>> u, du = np.zeros(10), np.zeros(10)
    >>> du[4] = 2.0    # a_y rising at 2 m/s^2 per second, from rest
    >>> p = preview(model.static_state(u), u, du)
    >>> round(p.time_to_lift_s, 2), p.first_wheel
    (4.71, 'tyre_left')

    """

    def __init__(self, system: LinearSystem, horizon_s: float, points: int):
        _check_settings(horizon_s, points)
        self.horizon_s, self.points = float(horizon_s), int(points)
        self.axles, self.wheels, rows = tyre_columns(system.output_names)
        points = self.points
        h = self.horizon_s / points
        d = system.discretize(h, 'foh')
        nx, nu = d.b_current.shape
        # The stacked maps of [x, u, du, 1] to each point's tyre forces (point-major rows).
        c, dd, e = system.c[rows], system.d[rows], system.e[rows]
        p, q, r, s = np.eye(nx), np.zeros((nx, nu)), np.zeros((nx, nu)), np.zeros(nx)
        blocks = []
        for j in range(points + 1):
            blocks.append(np.hstack([c @ p, c @ q + dd, c @ r + j * h * dd, (c @ s + e)[:, None]]))
            p, q, r, s = (d.ad @ p, d.ad @ q + d.b_current + d.b_next,
                          d.ad @ r + h * (j * d.b_current + (j + 1) * d.b_next),
                          d.ad @ s + d.constant)
        self._map = np.vstack(blocks)
        self._n = (nx, nu)
        self.time_s = np.arange(points + 1) * h

    def tyre_forces(self, x, u, du=None) -> np.ndarray:
        """Return every wheel's vertical tyre force at each point, (points + 1, wheels), N."""
        nx, nu = self._n
        du = np.zeros(nu) if du is None else du
        vector = np.concatenate([np.asarray(x, float), np.asarray(u, float),
                                 np.asarray(du, float), [1.0]])
        if len(vector) != nx + 2 * nu + 1:
            raise ValueError(f'x, u and du have {len(x)}, {len(u)} and {len(du)} values: '
                             f'expected {nx}, {nu} and {nu}')
        return (self._map @ vector).reshape(self.points + 1, len(self.wheels))

    def __call__(self, x, u, du=None) -> Preview:
        """
        Predict from state `x` under inputs `u` held, or extrapolated at `du` (per second).

        Returns
        -------
        Preview
            The points' times and tyre forces, each axle's predicted LTR and the time to the
            first wheel's lift (inf if none lifts within the horizon).

        """
        forces = self.tyre_forces(x, u, du)
        predicted = predicted_ltr(forces)
        off, j = first_off_road(forces)
        if j is None:
            return Preview(self.time_s, forces, predicted, math.inf, None)
        if j == 0:
            wheel = int(np.argmax(off[0]))
            return Preview(self.time_s, forces, predicted, 0.0, self.wheels[wheel])
        # Each wheel off the road at point j was on it at j - 1: where its force crossed zero.
        before, after = forces[j - 1], forces[j]
        fraction = np.where(off[j], before / np.where(off[j], before - after, 1.0), np.inf)
        wheel = int(np.argmin(fraction))
        time = self.time_s[j - 1] + (self.time_s[j] - self.time_s[j - 1]) * fraction[wheel]
        return Preview(self.time_s, forces, predicted, float(time), self.wheels[wheel])


def predictions_along(preview: RolloverPreview, states, inputs, step_s: float, every: int,
                      lateral_index: Optional[int] = None) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the rows' times and the look-ahead's predicted lift times along a run, as sim_node.

    Parameters
    ----------
    preview : RolloverPreview
        The look-ahead of the run's (linear) model.
    states, inputs : array_like
        The run's states (n, states) and inputs (n, inputs), a row every `step_s`.
    step_s : float
        The run's step, s.
    every : int
        Rows between predictions (sim_node: a published tick, every 10 steps at 100 Hz).
    lateral_index : int, optional
        The lateral acceleration's input: extrapolated at its slope over the `every` rows before
        (sim_node's last two samples); None: the inputs held.

    Returns
    -------
    times_s, lift_s : ndarray
        Each prediction's time and the absolute time it predicts the first wheel's lift at
        (inf: none within the horizon), s from the run's first row.

    """
    states, inputs = np.asarray(states, float), np.asarray(inputs, float)
    rows = np.arange(every, len(states), every)
    lift_s = np.empty(len(rows))
    for i, k in enumerate(rows):
        du = None
        if lateral_index is not None:
            du = np.zeros(inputs.shape[1])
            du[lateral_index] = (inputs[k, lateral_index] - inputs[k - every, lateral_index]) / (
                every * step_s)
        lift_s[i] = k * step_s + preview(states[k], inputs[k], du).time_to_lift_s
    return rows * step_s, lift_s


class NonlinearRolloverPreview:
    """
    The tyre loads, LTR and time to wheel lift a nonlinear model predicts over `horizon_s`.

    The model itself run ahead from the state by the node's integrator (`NonlinearStepper`:
    DOP853 with every lift-off and landing located) at a coarser step, `step_s` or less (a
    whole number of steps between points), the inputs held or extrapolated at du: its tyres
    lift and land instead of pulling, so a warning it gives is the nonlinear vehicle's own. A
    wheel lifts where its force first reaches zero (`metrics.off_road`), the time placed within
    the step by the two steps' forces before it; the predicted LTR and `Preview` are
    `RolloverPreview`'s. It costs a run of horizon / step steps (200 for 2 s: about 1.3 ms for
    the bus, 3.1 ms for the three-axle truck), which is why sim_node runs it every
    `rollover.nonlinear_preview_period_s` rather than at every tick.

    Parameters
    ----------
    model : NonlinearRollPlaneModel or NonlinearFullVehicleModel
        The model to run ahead.
    horizon_s : float
        How far ahead (s, > 0).
    points : int
        Preview points over the horizon (>= 1): the forces and LTR are reported at them.
    step_s : float, optional
        The largest integration step of the run ahead (s).

    """

    def __init__(self, model, horizon_s: float, points: int, step_s: float = 0.01):
        from ..physics.nonlinear import NonlinearDiscretisation
        _check_settings(horizon_s, points)
        if not (isinstance(step_s, numbers.Real) and math.isfinite(step_s) and step_s > 0):
            raise ValueError(f'step_s = {step_s!r}: must be positive and finite')
        self.model = model
        self.horizon_s, self.points = float(horizon_s), int(points)
        system = model.system
        self.axles, self.wheels, columns = tyre_columns(system.output_names)
        self._outputs = [system.output_names[i] for i in columns]
        h = self.horizon_s / self.points
        self.substeps = max(1, int(math.ceil(h / step_s - 1e-9)))
        self.step_s = h / self.substeps
        self.time_s = np.arange(self.points + 1) * h
        self._discrete = NonlinearDiscretisation(model, self.step_s, 'foh')
        self._stepper = None   # made at the first call, from its state
        n = self.points * self.substeps
        self._tau = self.step_s * np.arange(1, n + 1)

    def __call__(self, x, u, du=None) -> Preview:
        """Predict from state `x` under inputs `u` held, or extrapolated at `du` (per second)."""
        from ..physics.nonlinear import NonlinearStepper
        model = self.model
        u = model.inputs(u)
        rows = np.repeat(u[None, :], len(self._tau), axis=0)
        if du is not None:
            rows += self._tau[:, None] * np.asarray(du, float)[None, :]
        if self._stepper is None:
            self._stepper = NonlinearStepper(self._discrete, x, u)
        else:
            self._stepper.reset(x, u)
        stepper = self._stepper
        states = np.empty((len(rows) + 1, model.n_states))
        states[0] = stepper.x
        stepper.run_rows(np.ascontiguousarray(rows), states[1:])
        inputs = np.vstack([u, rows])
        forces = model.system.output(states, inputs, self._outputs)
        at_points = forces[::self.substeps]
        predicted = predicted_ltr(at_points)
        off, j = first_off_road(forces)
        if j is None:
            return Preview(self.time_s, at_points, predicted, math.inf, None)
        if j == 0:
            return Preview(self.time_s, at_points, predicted, 0.0,
                           self.wheels[int(np.argmax(off[0]))])
        # Off the road a tyre carries nothing: its force's fall over the two steps before
        # places the lift within the step (at most one step on).
        wheel = int(np.argmax(off[j]))
        before = forces[j - 1, wheel]
        fall = before - forces[j - 2, wheel] if j >= 2 else 0.0
        fraction = min(1.0, before / -fall) if fall < 0.0 else 1.0
        time = self.step_s * (j - 1 + fraction)
        return Preview(self.time_s, at_points, predicted, float(time), self.wheels[wheel])
