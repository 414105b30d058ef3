"""
Static rollover of the nonlinear full vehicle: each axle's wheel lift in order, and tip-over.

The roll plane's figures (`analysis.rollover`) for the whole vehicle. Under a quasi-static ramp of
the lateral acceleration a_y (+: a left turn, the right wheels outside) the inner wheels lift one
after another (a soft tandem's before a stiff front's, or the other way), each carrying less as
the body rolls; past the last the vehicle rests on its outer wheels only and the largest a_y with
an equilibrium is its tip-over threshold. A tilt table (SAE J2180: the platform's cross slope
ramped, gravity g cos(phi) into it and g sin(phi) along it) gives each wheel's lift angle the same
way. A rigid vehicle lifts every inner wheel and tips at once, at the rigid-body bound: the cg's
lateral distance from the line through the outer wheels' contacts over its height.

The path is followed by the body's roll: at each roll the other coordinates and the load (a_y / g,
or the tilt) are solved (`analysis.rollover.newton`, residuals scaled by the weight) with the
tyres' modes imposed: a lifted wheel off the road, the other inner ones on it with their lateral
force limited by friction, the outer ones sticking. Where an inner load changes sign between two
rolls, the lift is solved with that load zero and the roll free; where the load stops rising, its
maximum is refined by a golden-section search (the tip-over).
"""

import math
from typing import Callable, NamedTuple, Tuple

import numpy as np

from .rollover import golden_maximum, newton
from ..physics import nonlinear_kernel as modes
from ..physics.full_vehicle_nonlinear import NonlinearFullVehicleModel

ROLL_STEP_RAD = 2e-3
LOAD_STEP = 5e-3   # of a_y / g, or of the tilt (rad): the path's first step
MAX_STEPS = 4000
LATERAL, LONGITUDINAL = -2, -1   # the inputs' last two: a_y, a_x


class WheelLift(NamedTuple):
    """One wheel's lift on a load path: the load there (a_y in m/s^2, or the tilt in rad)."""

    wheel: str
    value: float


class FullVehicleRollover(NamedTuple):
    """A full vehicle's static rollover figures (a left turn: the left wheels lift)."""

    lifts: Tuple[WheelLift, ...]          # a_y, m/s^2, in order
    tip_over_m_per_s2: float              # the largest a_y with an equilibrium
    tilt_lifts: Tuple[WheelLift, ...]     # tilt-table angles, rad, in order
    tilt_tip_rad: float                   # the largest tilt with an equilibrium
    rigid_bound_m_per_s2: float           # g times the rigid-body bound
    rigid_tilt_rad: float                 # atan(rigid-body bound)

    def axle_lifts(self, tilt: bool = False) -> dict:
        """Return each axle's first inner-wheel lift (a_y, or the tilt), by axle name."""
        out = {}
        for lift in (self.tilt_lifts if tilt else self.lifts):
            out.setdefault(lift.wheel.rsplit('_', 1)[0], lift.value)
        return out


def rigid_bound(model: NonlinearFullVehicleModel, x=None) -> float:
    """
    Return the rigid-body bound a_y / g of a left turn: the cg's distance from the edge / height.

    A rigid vehicle on its right wheels tips about the edge of their support at the cg's
    station: the inner boundary of the supports' convex hull there, each support an axle's right
    contact, or for a bogie's two axles the point of their contacts' line at its pivot (the
    walking beam shares their load equally, so they bear as one support there). At rest (or in
    state x); the whole vehicle's cg: the body with its payloads and every axle.
    """
    if x is None:
        path = _Path(model, lambda s: (model, np.zeros(model.n_inputs)))
        x = path.state(path.at_load(0.0, model.design_coordinates, 'rest'))
    cg_y, cg_z, x_cg, _ = _whole_cg(model, x)
    v = model.vehicle
    contact = {name: (a.x_m, model.point(x, model.tyre_point(i, 1))[0][0])
               for i, (name, a) in enumerate(zip(v.axle_names, v.axles))}
    supports = [contact[name] for name in v.axle_names if v.bogie_of(name) is None]
    for bogie in v.bogies:
        (x0, y0), (x1, y1) = (contact[a] for a in bogie.axles)
        supports.append((bogie.pivot_x_m, y0 + (y1 - y0) * (bogie.pivot_x_m - x0) / (x1 - x0)))
    edges = [y0 + (y1 - y0) * (x_cg - x0) / (x1 - x0) if x1 != x0 else max(y0, y1)
             for (x0, y0) in supports for (x1, y1) in supports
             if x0 <= x_cg <= x1 and (x0, y0) != (x1, y1)]
    if not edges:
        edges = [y for _, y in supports]   # one support: its own contact
    return (cg_y - max(edges)) / cg_z


def _whole_cg(model, x):
    """Return the whole vehicle's cg (y, z), its station x and its mass."""
    total, y, z = 0.0, 0.0, 0.0
    for point, mass in model.masses:
        position = model.point(x, point)[0]
        total += mass
        y += mass * position[0]
        z += mass * position[1]
    x_cg = (model.body.mass_kg * model.body.cg_m[0] + sum(
        a.unsprung_mass_kg * a.x_m for a in model.vehicle.axles)) / total
    return y / total, z / total, x_cg, total


class _Path:
    """A load path: the model and the inputs at its parameter s (a_y / g, or the tilt)."""

    def __init__(self, model: NonlinearFullVehicleModel, at: Callable):
        self.model, self.at = model, at
        self.n = model.n_coordinates
        self.weight = model.total_mass_kg * model.vehicle.gravity_m_per_s2
        self.roll = model.coordinate_names.index('sprung_roll_rad')
        self.free = [i for i in range(self.n) if i != self.roll]
        n_tyres = model.n_tyres
        self.mode = np.array([modes.SATURATED if t % 2 == 0 else modes.STICK
                              for t in range(n_tyres)], dtype=np.int64)

    def state(self, q):
        return np.concatenate([q, np.zeros(self.n), self.model.design_anchors_m])

    def forces(self, q, s):
        model, u = self.at(s)
        return model.evaluate(self.state(q), u, self.mode)[2] / self.weight

    def loads(self, q, s):
        model, u = self.at(s)
        return model.tyre_loads(self.state(q), u, self.mode)

    def at_roll(self, roll, guess, what):
        """Solve (q, s) at a body roll from a guess (q's free entries and s)."""
        def coordinates(z):
            q = np.empty(self.n)
            q[self.free], q[self.roll] = z[:-1], roll
            return q
        z = newton(lambda z: self.forces(coordinates(z), z[-1]), guess, what)
        return coordinates(z), float(z[-1]), z

    def at_load(self, s, guess, what):
        """Solve q at the load s (every coordinate free)."""
        return newton(lambda q: self.forces(q, s), guess, what)

    def lifted_clear(self, q, s) -> bool:
        """Return whether every lifted wheel is clear of the road (its contact's g <= 0)."""
        from ..physics import full_vehicle_kernel as k
        model, u = self.at(s)
        g = model.evaluate(self.state(q), u, self.mode)[1][:, k.F_SWITCH:k.F_SWITCH + 2]
        g = g.reshape(-1)
        return all(g[t] <= 1e-9 * self.weight for t in range(len(g))
                   if self.mode[t] == modes.OFF)

    def lift(self, q0, s0, tyre, what):
        """Solve the equilibrium with `tyre`'s load zero, the roll free: (q, s)."""
        def residual(z):
            q, s = z[:-1], z[-1]
            return np.concatenate([self.forces(q, s), self.loads(q, s)[tyre:tyre + 1]
                                   / self.weight])
        z = newton(residual, np.concatenate([q0, [s0]]), what)
        return z[:-1], float(z[-1])


def _follow(path: _Path, q_rest, what: str):
    """
    Follow a load path from rest: each inner wheel's lift (tyre, s) in order, and the largest s.

    The path's first maximum is its tip-over: past it a ramp cannot follow. After a lift the
    path goes on in the direction of the body's roll in which the lifted wheels stay off the
    road (a vehicle that tips as it lifts has the load falling in it). Raise ArithmeticError if
    the load still rises MAX_STEPS roll steps on, and ValueError if an outer tyre would have to
    pull beyond friction (the vehicle slides before it rolls).
    """
    model = path.model
    inner = [t for t in range(model.n_tyres) if t % 2 == 0]
    roll = q_rest[path.roll]
    z = np.concatenate([q_rest[path.free], [0.0]])
    q, s = q_rest, 0.0
    previous_loads = path.loads(q, s)
    lifts = []
    history = [(roll, s, z)]
    # Steps of the roll worth about LOAD_STEP of the load at first (ROLL_STEP_RAD at most): a
    # stiff vehicle lifts and tips within a small roll.
    probe = path.at_load(LOAD_STEP, q_rest, f'{what} at {LOAD_STEP:g}')
    slope = (probe[path.roll] - roll) / LOAD_STEP
    step = min(ROLL_STEP_RAD, abs(slope) * LOAD_STEP)
    direction = 1.0 if slope >= 0.0 else -1.0
    turned = False
    for _ in range(MAX_STEPS):
        trial_roll = roll + direction * step
        q_new, s_new, z_new = path.at_roll(trial_roll, z, f'{what} at body roll {trial_roll:.6g}')
        if not path.lifted_clear(q_new, s_new):
            if turned or not lifts:
                raise ArithmeticError(f'{what}: a lifted wheel comes back to the road at body '
                                      f'roll {trial_roll:.6g}')
            direction, turned = -direction, True
            continue
        turned = True
        loads = path.loads(q_new, s_new)
        crossing = [t for t in inner if path.mode[t] != modes.OFF and loads[t] <= 0.0]
        if crossing:
            # The first to cross, by the loads' linear interpolation in the roll.
            fractions = {t: previous_loads[t] / (previous_loads[t] - loads[t]) for t in crossing}
            tyre = min(fractions, key=fractions.get)
            f = fractions[tyre]
            q_lift, s_lift = path.lift(q + f * (q_new - q), s + f * (s_new - s), tyre,
                                       f'{what}: lift of {model.vehicle.wheel_names[tyre]}')
            _check_grip(path, q_lift, s_lift, what)
            lifts.append((tyre, s_lift))
            path.mode[tyre] = modes.OFF
            q, s, roll = q_lift, s_lift, q_lift[path.roll]
            z = np.concatenate([q[path.free], [s]])
            previous_loads = path.loads(q, s)
            history = [(roll, s, z)]   # the path in these modes starts here
            turned = False
            continue
        if s_new < s:
            return lifts, _maximum(path, history + [(trial_roll, s_new, z_new)], what)
        _check_grip(path, q_new, s_new, what)
        q, s, roll, z, previous_loads = q_new, s_new, trial_roll, z_new, loads
        history.append((roll, s, z))
    raise ArithmeticError(f'{what}: the load still rises {MAX_STEPS} roll steps on')


def _maximum(path, history, what):
    """Refine the path's largest s between the last rolls by a golden-section search."""
    rolls = [h[0] for h in history]
    values = [h[1] for h in history]
    best = int(np.argmax(values))
    if best == len(values) - 1 or best == 0:
        return values[best]
    low, high = sorted((rolls[best - 1], rolls[best + 1]))
    guesses = {h[0]: h[2] for h in history}

    def value(roll):
        nearest = min(guesses, key=lambda r: abs(r - roll))
        _, s, z = path.at_roll(roll, guesses[nearest], f'{what} at body roll {roll:.6g}')
        guesses[roll] = z
        return s

    return max(max(values), golden_maximum(value, low, high))


def _check_grip(path, q, s, what):
    """Raise ValueError if a sticking (outer) tyre at rest in q pulls beyond friction."""
    from ..physics import full_vehicle_kernel as k
    model, u = path.at(s)
    forces = model.evaluate(path.state(q), u, path.mode)[1]
    for axle, a in enumerate(model.vehicle.axles):
        mu = a.tyre_friction_coefficient
        lateral, load = forces[axle, k.F_TYRE_LATERAL + 1], forces[axle, k.F_TYRE_VERTICAL + 1]
        if mu > 0.0 and abs(lateral) > mu * load * (1.0 + 1e-9):
            raise ValueError(
                f'{what}: the outer tyre of axle {model.vehicle.axle_names[axle]} would slide '
                f'first: {abs(lateral):.6g} N sideways on {load:.6g} N, beyond its '
                f'tyre_friction_coefficient = {mu:g} (the vehicle slides off before it rolls)')


def lateral_path(model: NonlinearFullVehicleModel):
    """Return the lateral-acceleration path's lifts [(tyre, a_y)] and its largest a_y (m/s^2)."""
    g = model.vehicle.gravity_m_per_s2

    def at(s):
        u = np.zeros(model.n_inputs)
        u[LATERAL] = s * g
        return model, u
    path = _Path(model, at)
    lifts, top = _follow(path, path.at_load(0.0, model.design_coordinates, 'rest'),
                         'lateral acceleration ramp')
    return [(t, s * g) for t, s in lifts], top * g


def tilt_path(model: NonlinearFullVehicleModel):
    """Return the tilt table's lifts [(tyre, tilt)] and its largest tilt (rad)."""
    g = model.vehicle.gravity_m_per_s2
    tilted = {}

    def at(phi):
        if phi not in tilted:
            tilted.clear()
            tilted[phi] = model.on_tilt_table(phi)
        u = np.zeros(model.n_inputs)
        u[LATERAL] = g * math.sin(phi)
        return tilted[phi], u
    path = _Path(model, at)
    return _follow(path, path.at_load(0.0, model.design_coordinates, 'rest'), 'tilt table')


def rollover(model: NonlinearFullVehicleModel) -> FullVehicleRollover:
    """Return a full vehicle's static rollover figures (a FullVehicleRollover)."""
    wheels = model.vehicle.wheel_names
    lifts, tip = lateral_path(model)
    tilt_lifts, tilt_tip = tilt_path(model)
    bound = rigid_bound(model)
    return FullVehicleRollover(tuple(WheelLift(wheels[t], v) for t, v in lifts), tip,
                               tuple(WheelLift(wheels[t], v) for t, v in tilt_lifts), tilt_tip,
                               model.vehicle.gravity_m_per_s2 * bound, math.atan(bound))
