"""
Nonlinear roll-plane model: the 5-DOF rigid-rod vehicle at any angle, without linearisation.

The geometry is chapter 2's (the kinetostatic model's points): the Panhard rod a rigid link of
length L from E on the axle to S on the body, the body placed from S, the springs and dampers
along their own axes between their body and axle points (the springs preloaded so that the
nominal pose is the static equilibrium, each with a bump and a rebound stop beyond clearances
from its static length, off unless given a stiffness), gravity on each mass where it is. Tyres
are unilateral point contacts rigidly attached to the axle at road level under each wheel: the
vertical force is k_t times the compression plus c_t times its rate, never below zero; a wheel
off the road carries no vertical and no lateral force. The overturning moment and the springs'
geometric stiffness come out by themselves.

Generalised coordinates q = [unsprung_y_m, unsprung_z_m, unsprung_roll_rad, rod_angle_rad,
sprung_roll_rad]: the axle cg in the road frame (REP 103: y left, z up, roll about +x; origin on
the road under the axle cg at rest), the rod's elevation angle of S over E, and the body's roll.
The massless rod carries no coordinate of its own; the body's lateral and vertical position
follow from E, the rod angle and the roll. State x = [q, q', tyre anchors]: each tyre's lateral
spring runs from its contact point to an anchor on the road (y, m), which stays put while the
tyre is on the road and follows the contact point while it is off (the deflection is held in the
air and the spring takes up again where it left off on landing: energy is neither made nor lost
at a lift-off or a landing). Inputs u as the linear models':
road elevation left/right (m), their rates (m/s), lateral acceleration a_y (m/s^2, d'Alembert
force -m a_y on each mass).

The equations of motion are Lagrange's, M(q) q'' = Q(q, q', u) - m_s J_G(q)^T gamma(q, q'), with
M from the masses' cg Jacobians and gamma the velocity-quadratic part of the sprung cg's
acceleration.
"""

import copy
from functools import lru_cache
import math
from typing import NamedTuple, Optional

import numpy as np

from .kinetostatics import KinetostaticModel
from .parameters import ModelOptions, ParameterError, VehicleParameters
from .roll_plane import (
    full_inputs,
    geometry,
    N_INPUTS,
    ROAD_LEFT,
    ROAD_RIGHT,
    RollPlaneModel,
)

COORDINATE_NAMES = ('unsprung_y_m', 'unsprung_z_m', 'unsprung_roll_rad', 'rod_angle_rad',
                    'sprung_roll_rad')
N_COORDINATES = len(COORDINATE_NAMES)
Y_U, Z_U, ROLL_U, ROD_ANGLE, ROLL_S = range(N_COORDINATES)
STATE_NAMES = (COORDINATE_NAMES + tuple(f'{name}_rate' for name in COORDINATE_NAMES)
               + ('tyre_anchor_left_y_m', 'tyre_anchor_right_y_m'))
N_STATES = len(STATE_NAMES)
ANCHORS = slice(2 * N_COORDINATES, N_STATES)
# The fixed-step methods of both nonlinear models (`integration.method`; a kernel's code for one
# is its index here, `nonlinear_kernel.DOP853_METHOD` and `RK4_METHOD`): DOP853's 8th-order
# solution, each switch placed by stepping to each trial time; the classical 4th-order
# Runge-Kutta, each switch placed on the step's cubic Hermite interpolant.
INTEGRATION_METHODS = ('dop853', 'rk4')


def method_code(method: str) -> int:
    """Return a fixed-step method's code in the kernels; raise ParameterError for another name."""
    if method not in INTEGRATION_METHODS:
        raise ParameterError(f'integration.method = {method!r}: one of '
                             f'{", ".join(INTEGRATION_METHODS)}')
    return INTEGRATION_METHODS.index(method)


@lru_cache(maxsize=None)
def _kernel():
    """Import the compiled kernel on first use (numba's import costs about a second)."""
    from . import nonlinear_kernel
    return nonlinear_kernel


def _rotate(angle, r):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * r[0] - s * r[1], s * r[0] + c * r[1]])


def _perp(r):
    """Return r turned by +90 deg: d/dtheta of R(theta) r0 is R(theta) perp(r0)."""
    return np.array([-r[1], r[0]])


class Point(NamedTuple):
    """A point's position (road frame) and its Jacobian d(position)/dq (2 x 5)."""

    position: np.ndarray
    jacobian: np.ndarray


class Forces(NamedTuple):
    """The elements' forces in a state (N; springs, dampers and tyres positive in compression)."""

    spring: np.ndarray         # left, right: along the spring's axis
    damper: np.ndarray         # left, right
    tyre_vertical: np.ndarray  # left, right: >= 0, zero off the road
    tyre_lateral: np.ndarray   # left, right: the road's force on the tyre, + to the left
    in_contact: np.ndarray     # left, right: bool


class NonlinearRollPlaneModel:
    """The 5-DOF rigid-rod roll-plane model of one vehicle, nonlinear (see the module)."""

    coordinate_names = COORDINATE_NAMES

    def __init__(self, params: VehicleParameters):
        self.params = p = params
        self.n_coordinates = N_COORDINATES
        self.n_states = N_STATES
        self._s = p.axle_end_sign
        self._g = p.gravity_m_per_s2
        r0 = p.unsprung_cg_height_m
        d1 = p.sprung_cg_above_rod_m - p.sprung_cg_above_base_m
        sc = self._s * p.rod_body_half_track_m
        self._e_local = np.array([self._s * p.rod_axle_half_track_m, p.rod_above_unsprung_cg_m])
        self._cg_local = np.array([sc + p.sprung_cg_lateral_offset_m, p.sprung_cg_above_rod_m])
        # Body-side and axle-side points of the springs and dampers, left then right.
        springs = (p.half_spring_track_m, -p.half_spring_track_m)
        dampers = (p.half_damper_track_m, -p.half_damper_track_m)
        self._spring_top = [np.array([sc + a, d1]) for a in springs]
        self._spring_bottom = [np.array([a, 0.0]) for a in springs]
        self._damper_top = [np.array([sc + a, d1]) for a in dampers]
        self._damper_bottom = [np.array([a, 0.0]) for a in dampers]
        self._contact = [np.array([b, -r0]) for b in (p.half_tyre_track_m, -p.half_tyre_track_m)]
        # The springs' free lengths are the kinetostatic model's: the symmetric vehicle rests at
        # roll 0 and the installation angle.
        self.spring_free_length_m = KinetostaticModel(p).free_lengths_m
        self.nominal_coordinates = np.array([0.0, r0, 0.0, p.rod_installation_angle_rad, 0.0])
        # The tyres' free heights: at the nominal pose on a flat road they carry the whole
        # vehicle (the weights' moment about the axle centre shares it between them).
        self.tyre_free_compression_m = self._tyre_preload() / p.tyre_vertical_stiffness_n_per_m
        # The anchors at rest: under the contact points of the nominal pose.
        self.rest_anchors_m = np.array([self.axle_point(self.nominal_coordinates, c).position[0]
                                        for c in self._contact])
        self.spring_static_length_m = np.array([self._spring_length(self.nominal_coordinates, i)
                                                for i in range(2)])
        # The springs' loads at rest (statics, whatever their rate): a spring table adds to it.
        self.spring_static_load_n = p.spring_rate_n_per_m * (self.spring_free_length_m
                                                             - self.spring_static_length_m)
        self.tables = {'spring': p.spring_table, 'damper': p.damper_table,
                       'bump_stop': p.bump_stop_table, 'rebound_stop': p.rebound_stop_table}
        self.parameter_vector = self._parameter_vector()
        self.geometry = geometry(p)   # the points at rest, as the linear models have them

    def _parameter_vector(self) -> np.ndarray:
        """Return the compiled kernel's parameters (`nonlinear_kernel.PARAMETER_NAMES`)."""
        p = self.params
        values = {
            'sprung_mass': p.sprung_mass_kg, 'unsprung_mass': p.unsprung_mass_kg,
            'sprung_inertia': p.sprung_roll_inertia_kg_m2,
            'unsprung_inertia': p.unsprung_roll_inertia_kg_m2, 'gravity': self._g,
            'axle_end_sign': self._s, 'rod_length': p.rod_length_m,
            'e_y': self._e_local[0], 'e_z': self._e_local[1],
            'cg_y': self._cg_local[0], 'cg_z': self._cg_local[1],
            'spring_rate': p.spring_rate_n_per_m, 'damping': p.damping_n_s_per_m,
            'tyre_stiffness': p.tyre_vertical_stiffness_n_per_m,
            'tyre_damping': p.tyre_vertical_damping_n_s_per_m,
            'tyre_lateral_stiffness': p.tyre_lateral_stiffness_n_per_m,
            'tyre_lateral_damping': p.tyre_lateral_damping_n_s_per_m,
            'tyre_friction': p.tyre_friction_coefficient,
            'element_top_z': self._spring_top[0][1], 'tyre_z': self._contact[0][1],
            'inverse_total_mass': 1.0 / (p.sprung_mass_kg + p.unsprung_mass_kg),
            'sprung_share': p.sprung_mass_kg / (p.sprung_mass_kg + p.unsprung_mass_kg),
            'reduced_mass': (p.sprung_mass_kg * p.unsprung_mass_kg
                             / (p.sprung_mass_kg + p.unsprung_mass_kg)),
            'bump_stop_clearance': p.bump_stop_clearance_m,
            'bump_stop_stiffness': p.bump_stop_stiffness_n_per_m,
            'rebound_stop_clearance': p.rebound_stop_clearance_m,
            'rebound_stop_stiffness': p.rebound_stop_stiffness_n_per_m,
        }
        for i, side in enumerate(('left', 'right')):
            values[f'spring_top_y_{side}'] = self._spring_top[i][0]
            values[f'spring_bottom_y_{side}'] = self._spring_bottom[i][0]
            values[f'damper_top_y_{side}'] = self._damper_top[i][0]
            values[f'damper_bottom_y_{side}'] = self._damper_bottom[i][0]
            values[f'tyre_y_{side}'] = self._contact[i][0]
            values[f'spring_free_length_{side}'] = self.spring_free_length_m[i]
            values[f'tyre_free_compression_{side}'] = self.tyre_free_compression_m[i]
            values[f'spring_static_length_{side}'] = self.spring_static_length_m[i]
            values[f'spring_static_force_{side}'] = self.spring_static_load_n[i]
        # The tables' points after the named values: each table's abscissae, then its forces.
        points = []
        start = len(_kernel().PARAMETER_NAMES)
        for name, table in self.tables.items():
            values[f'{name}_table_start'] = start + len(points)
            values[f'{name}_table_points'] = len(table.x)
            points.extend(table.x)
            points.extend(table.f)
        return np.array([values[name] for name in _kernel().PARAMETER_NAMES] + points,
                        dtype=float)

    # --- kinematics -----------------------------------------------------------------------------
    def axle_point(self, q, local) -> Point:
        """Return a point fixed to the axle at `local` from its cg."""
        jac = np.zeros((2, N_COORDINATES))
        jac[0, Y_U] = jac[1, Z_U] = 1.0
        jac[:, ROLL_U] = _rotate(q[ROLL_U], _perp(local))
        return Point(np.array([q[Y_U], q[Z_U]]) + _rotate(q[ROLL_U], local), jac)

    def body_point(self, q, local) -> Point:
        """Return a point fixed to the body at `local` from S (in the body's unrolled axes)."""
        e = self.axle_point(q, self._e_local)
        alpha = q[ROD_ANGLE]
        s, length = self._s, self.params.rod_length_m
        rod = length * np.array([-s * np.cos(alpha), np.sin(alpha)])
        jac = e.jacobian.copy()
        jac[:, ROD_ANGLE] = length * np.array([s * np.sin(alpha), np.cos(alpha)])
        jac[:, ROLL_S] = _rotate(q[ROLL_S], _perp(local))
        return Point(e.position + rod + _rotate(q[ROLL_S], local), jac)

    def sprung_cg(self, q) -> Point:
        """Return the sprung mass's cg."""
        return self.body_point(q, self._cg_local)

    def mass_matrix(self, q) -> np.ndarray:
        """Return M(q) (5 x 5): the masses' translations and rolls."""
        p = self.params
        jg = self.sprung_cg(q).jacobian
        m = p.sprung_mass_kg * jg.T @ jg
        m[Y_U, Y_U] += p.unsprung_mass_kg
        m[Z_U, Z_U] += p.unsprung_mass_kg
        m[ROLL_U, ROLL_U] += p.unsprung_roll_inertia_kg_m2
        m[ROLL_S, ROLL_S] += p.sprung_roll_inertia_kg_m2
        return m

    # --- forces ---------------------------------------------------------------------------------
    def _tyre_preload(self):
        """Vertical tyre forces (left, right) holding the vehicle at its nominal pose."""
        p = self.params
        q = self.nominal_coordinates
        w_s, w_u = p.sprung_mass_kg * self._g, p.unsprung_mass_kg * self._g
        cg_y = self.sprung_cg(q).position[0]
        contacts = [self.axle_point(q, c).position[0] for c in self._contact]
        # F_l + F_r = W; moments about the axle cg: F_l y_l + F_r y_r = w_s cg_y (+ w_u 0).
        a = np.array([[1.0, 1.0], contacts])
        return np.linalg.solve(a, np.array([w_s + w_u, w_s * cg_y]))

    def _spring_length(self, q, side):
        """Return a spring's length between its body and axle points."""
        top = self.body_point(q, self._spring_top[side]).position
        return float(np.hypot(*(top - self.axle_point(q, self._spring_bottom[side]).position)))

    def _evaluate(self, x, u, mode=None, sprung_force_n=(0.0, 0.0)):
        """Evaluate the compiled model: (q'', the kernel's forces vector, Q), fresh arrays."""
        kernel = _kernel()
        q, qd, anchors = self._state(x)
        x = np.concatenate([q, qd, anchors])
        mode = np.full(2, kernel.BY_STATE) if mode is None else np.asarray(mode, np.int64)
        acc, forces, gen = (np.zeros(N_COORDINATES), np.zeros(kernel.N_FORCES),
                            np.zeros(N_COORDINATES))
        kernel.evaluate(x, full_inputs(u), mode, self.parameter_vector,
                        float(sprung_force_n[0]), float(sprung_force_n[1]), acc, forces, gen)
        return acc, forces, gen

    def forces(self, x, u, mode=None) -> Forces:
        """Return the elements' forces in state x under inputs u (tyre modes by x, or imposed)."""
        k = _kernel()
        f = self._evaluate(x, u, mode)[1]
        return Forces(f[k.F_SPRING:k.F_SPRING + 2], f[k.F_DAMPER:k.F_DAMPER + 2],
                      f[k.F_TYRE_VERTICAL:k.F_TYRE_VERTICAL + 2],
                      f[k.F_TYRE_LATERAL:k.F_TYRE_LATERAL + 2],
                      f[k.F_CONTACT:k.F_CONTACT + 2] == 1.0)

    def _state(self, x):
        """Return (q, q', anchors) of x; a state of [q, q'] only has the anchors at rest."""
        x = np.asarray(x, float)
        anchors = x[ANCHORS] if len(x) == N_STATES else self.rest_anchors_m
        return x[:N_COORDINATES], x[N_COORDINATES:2 * N_COORDINATES], anchors

    def generalised_forces(self, x, u, sprung_force_n=(0.0, 0.0), mode=None) -> np.ndarray:
        """
        Return Q(q, q', u) less the velocity-quadratic term, with an extra force at the cg.

        `mode`: each tyre on the road (1) or off it (0), imposed; None: by the state.
        """
        return self._evaluate(x, u, mode, sprung_force_n)[2]

    def tyre_loads(self, x, u, mode=None) -> np.ndarray:
        """Return the tyres' vertical forces (N, left, right), modes by the state or imposed."""
        k = _kernel()
        return self._evaluate(x, u, mode)[1][k.F_TYRE_VERTICAL:k.F_TYRE_VERTICAL + 2].copy()

    def on_tilt_table(self, tilt_rad: float) -> 'NonlinearRollPlaneModel':
        """
        Return this vehicle on a platform tilted by tilt_rad (+: its left side up).

        Gravity's component into the platform, g cos(tilt), loads the masses; its component along
        it, g sin(tilt), is the lateral acceleration input the caller gives. The springs' and
        tyres' free lengths stay the vehicle's own: on the tilted platform it rises on them.
        """
        tilted = copy.copy(self)
        tilted._g = self._g * math.cos(tilt_rad)
        tilted.parameter_vector = self.parameter_vector.copy()
        tilted.parameter_vector[_kernel().G] = tilted._g
        return tilted

    # --- dynamics -------------------------------------------------------------------------------
    def accelerations(self, x, u, mode=None) -> np.ndarray:
        """Return q'' in state x under inputs u (tyre modes by the state, or imposed)."""
        return self._evaluate(x, u, mode)[0]

    def derivative(self, x, u, mode=None) -> np.ndarray:
        """Return x' = [q', q'', the anchors' rates] (a full state)."""
        k = _kernel()
        acc, forces, _ = self._evaluate(x, u, mode)
        return np.concatenate([self._state(x)[1], acc,
                               forces[k.F_ANCHOR_RATE:k.F_ANCHOR_RATE + 2]])

    def energy(self, x, u=None) -> float:
        """Return the kinetic, elastic and gravitational energy of x in J, on the road of u."""
        p = self.params
        u = np.zeros(N_INPUTS) if u is None else u
        q, qd, anchors = self._state(x)
        kinetic = 0.5 * qd @ self.mass_matrix(q) @ qd
        elastic = 0.0
        for i in range(2):
            elastic += self._spring_energy(self._spring_length(q, i), i)
            point = self.axle_point(q, self._contact[i])
            compression = self.tyre_compression(x, u, i)
            if compression > 0.0:
                elastic += 0.5 * p.tyre_vertical_stiffness_n_per_m * compression ** 2
            # The lateral deflection's energy, held while the tyre is off the road.
            slip = point.position[0] - anchors[i]
            elastic += 0.5 * p.tyre_lateral_stiffness_n_per_m * slip ** 2
        gravity = self._g * (p.sprung_mass_kg * self.sprung_cg(q).position[1]
                             + p.unsprung_mass_kg * q[Z_U])
        return float(kinetic + elastic + gravity)

    def _spring_energy(self, length, side) -> float:
        """Return a spring's elastic energy at `length`, with its stops (J; 0 at rest)."""
        p, tables = self.params, self.tables
        static = self.spring_static_length_m[side]
        compression = static - length
        free = self.spring_free_length_m[side]
        if tables['spring']:
            energy = (self.spring_static_load_n[side] * compression
                      + tables['spring'].integral(0.0, compression))
        else:
            energy = 0.5 * p.spring_rate_n_per_m * ((free - length) ** 2 - (free - static) ** 2)
        # The stops: springs of their own beyond their clearances.
        for name, stiffness, beyond in (
                ('bump_stop', p.bump_stop_stiffness_n_per_m,
                 compression - p.bump_stop_clearance_m),
                ('rebound_stop', p.rebound_stop_stiffness_n_per_m,
                 -compression - p.rebound_stop_clearance_m)):
            if beyond > 0.0:
                table = tables[name]
                energy += table.integral(0.0, beyond) if table else 0.5 * stiffness * beyond ** 2
        return float(energy)

    def tyre_compression(self, x, u, side: int) -> float:
        """Return a tyre's compression (m; < 0: off the road by as much); side 0 left, 1 right."""
        point = self.axle_point(self._state(x)[0], self._contact[side])
        return float(u[(ROAD_LEFT, ROAD_RIGHT)[side]] - point.position[1]
                     + self.tyre_free_compression_m[side])

    def modes(self, x, u) -> np.ndarray:
        """Return each tyre's mode in state x under inputs u: sticking on the road, or off it."""
        k = _kernel()
        return (self._evaluate(x, u)[1][k.F_SWITCH:k.F_SWITCH + 2] > 0.0).astype(np.int64)

    def simulate(self, x0, u, duration_s: float, rtol=1e-11, atol=1e-12, max_step=2.5e-4,
                 t_eval=None, breakpoints_s=()):
        """Integrate from x0 with scipy's DOP853, the switches located: `reference_simulate`."""
        return reference_simulate(self, x0, u, duration_s, rtol, atol, max_step, t_eval,
                                  breakpoints_s)

    # --- the reference's protocol (reference_simulate) ------------------------------------------
    n_switches = property(lambda self: _kernel().N_SWITCHES,
                          doc="The switching functions: each tyre's contact, then its slide.")
    road_columns = (ROAD_LEFT, ROAD_RIGHT)

    def switching_functions(self, x, u, slope, mode) -> np.ndarray:
        """Return the switching functions under `mode` (`nonlinear_kernel.switching`)."""
        g = np.zeros(_kernel().N_SWITCHES)
        _kernel().switching(x, full_inputs(u), slope, mode, self.parameter_vector, g)
        return g

    def switch_is_active(self, mode, k) -> bool:
        """Return whether switch k is on under `mode`."""
        return bool(_kernel().switch_active(mode, k))

    def switch_mode(self, x, u, mode, k):
        """Switch `mode` across switch k at x (both in place; `nonlinear_kernel.switch`)."""
        _kernel().switch(x, full_inputs(u), mode, self.parameter_vector, k)

    def hold_slides(self, x, u, mode):
        """Hold each sliding tyre's anchor on the friction limit (in place)."""
        _kernel().hold_slides(x, full_inputs(u), mode, self.parameter_vector)

    # --- equilibria -----------------------------------------------------------------------------
    def static_coordinates(self, u=None, sprung_force_n=(0.0, 0.0),
                           held: Optional[np.ndarray] = None, guess=None,
                           tolerance=1e-10) -> np.ndarray:
        """
        Return q at rest under constant inputs u (and an extra force at the sprung cg).

        `held` fixes the axle (y, z, roll) and solves for the rod angle and the body's roll
        only, as the kinetostatic model does. Newton iteration on Q(q) = 0 with a numerical
        Jacobian; raise ArithmeticError if it does not converge.
        """
        from scipy.optimize import root

        u = np.zeros(N_INPUTS) if u is None else full_inputs(u)
        q0 = self.nominal_coordinates.copy() if guess is None else np.array(guess, float)
        free = [ROD_ANGLE, ROLL_S] if held is not None else list(range(N_COORDINATES))
        if held is not None:
            q0[[Y_U, Z_U, ROLL_U]] = held
        scale = self.params.sprung_mass_kg * self._g

        def residual(z):
            q = q0.copy()
            q[free] = z
            x = np.concatenate([q, np.zeros(N_COORDINATES)])
            return self.generalised_forces(x, u, sprung_force_n)[free] / scale

        # hybr may stop short on a stiff (near-rigid) vehicle, or report no progress once the
        # residual is at round-off: the residual decides, and a restart from where it stopped
        # (a fresh Jacobian) gets another chance.
        z = q0[free]
        for _ in range(3):
            solution = root(residual, z, method='hybr', tol=tolerance * 1e-2)
            z = solution.x
            if np.max(np.abs(residual(z))) <= tolerance:
                q = q0.copy()
                q[free] = z
                return q
        raise ArithmeticError(f'nonlinear static equilibrium not found: {solution.message}')

    def static_state(self, u=None) -> np.ndarray:
        """Return the static state [q, 0, anchors at rest] under constant inputs u."""
        return np.concatenate([self.static_coordinates(u), np.zeros(N_COORDINATES),
                               self.rest_anchors_m])

    def geometric_roll_stiffness(self, x0=None) -> dict:
        """
        Return the roll stiffness terms of the preloads and weights the linear models leave out.

        At a static state x0 (default: at rest), N m/rad, each on the rolls of the linear 5-DOF
        model's coordinates:
        `spring_preload_tilt`: a compressed spring tilts when body and axle roll relative to
        each other; with its top d1 above S, its bottom h below S, its length l = d1 + h and
        its compression P, it gives P d1 h / l on the relative roll (theta_s - theta_u), summed
        over both springs (stabilising);
        `tyre_preload`: the vertical tyre forces at contact points r0 below the axle cg move
        sideways as the axle rolls: -(F_left + F_right) r0 on theta_u;
        `sprung_weight_at_rod`: the sprung weight rides on E, h above the axle cg: -m_s g h on
        theta_u.
        The linear models' overturning option (-m_s g H on theta_s) is the sprung weight's own
        term; the nonlinear model has all four by itself.
        """
        p = self.params
        x0 = self.static_state() if x0 is None else np.asarray(x0, float)
        q = x0[:N_COORDINATES]
        forces = self.forces(x0, np.zeros(N_INPUTS))
        d1 = p.sprung_cg_above_rod_m - p.sprung_cg_above_base_m
        h = p.rod_above_unsprung_cg_m
        lengths = [self._spring_length(q, i) for i in range(2)]
        return {
            'spring_preload_tilt': float(sum(f * d1 * h / length
                                             for f, length in zip(forces.spring, lengths))),
            'tyre_preload': float(-forces.tyre_vertical.sum() * p.unsprung_cg_height_m),
            'sprung_weight_at_rod': float(-p.sprung_mass_kg * self._g * h),
        }

    def linearised(self, x0, u0, step=1e-7):
        """
        Return (A, B): central-difference Jacobians of x' = f(x, u) at (x0, u0).

        The steps are `step` times each variable's scale (m, rad, m/s, rad/s and the inputs).
        """
        x0, u0 = np.asarray(x0, float), np.asarray(u0, float)
        a = np.empty((self.n_states, self.n_states))
        b = np.empty((self.n_states, N_INPUTS))
        for i in range(self.n_states):
            dx = np.zeros(self.n_states)
            dx[i] = step
            a[:, i] = (self.derivative(x0 + dx, u0) - self.derivative(x0 - dx, u0)) / (2 * step)
        for i in range(N_INPUTS):
            du = np.zeros(N_INPUTS)
            du[i] = step
            b[:, i] = (self.derivative(x0, u0 + du) - self.derivative(x0, u0 - du)) / (2 * step)
        return a, b

    @property
    def system(self) -> 'NonlinearOutputs':
        """Return the labelled output map (the linear models' outputs, and the contacts)."""
        return NonlinearOutputs(self)

    # --- the integrator's protocol (NonlinearStepper) -------------------------------------------
    n_inputs = N_INPUTS
    counter_names = property(lambda self: _kernel().COUNTER_FIELDS,
                             doc='The event counters the integrator keeps, by name.')

    def full_state(self, x) -> np.ndarray:
        """Return x as a full state [q, q', anchors] (a state of [q, q']: the anchors at rest)."""
        return np.concatenate(self._state(x))

    def inputs(self, u) -> np.ndarray:
        """Return u as full input rows (`roll_plane.full_inputs`)."""
        return full_inputs(u)

    def integrator_work(self, method: str = 'dop853'):
        """Return fresh work arrays for the compiled integrator (integrating by `method`)."""
        return _kernel().make_work(method_code(method))

    def step_rows(self, x, u_start, rows, dt_s, foh, mode, counters, work, states) -> int:
        """Take one fixed step per input row (`nonlinear_kernel.advance`); return the steps."""
        return _kernel().advance(x, u_start, rows, dt_s, foh, mode, self.parameter_vector,
                                 counters, work, states)


@lru_cache(maxsize=None)
def compile_integrator() -> None:
    """
    Compile (or load from numba's cache) the fixed-step integrator and the outputs, once.

    Numba compiles a function, and all it calls, when it is first called with a set of argument
    types, whatever the arguments hold: a call over no rows does it without stepping. sim_node
    calls this while it builds the model, before it subscribes, so that its first tick does not
    stall for the compilation while inputs arrive.
    """
    k = _kernel()
    model = NonlinearRollPlaneModel(VehicleParameters())
    x = model.static_state()
    mode = model.modes(x, np.zeros(N_INPUTS))
    k.advance(x, np.zeros(N_INPUTS), np.zeros((0, N_INPUTS)), 1e-3, True, mode,
              model.parameter_vector, np.zeros(k.N_COUNTERS), k.make_work(),
              np.zeros((0, N_STATES)))
    model.system.output_of(x, np.zeros(N_INPUTS), mode)


def reference_simulate(model, x0, u, duration_s: float, rtol=1e-11, atol=1e-12,
                       max_step=2.5e-4, t_eval=None, breakpoints_s=()):
    """
    Integrate a nonlinear model from x0 for `duration_s` with scipy's DOP853.

    Return (times, states (n, model.n_states), switches). Either nonlinear model (the roll
    plane's or a full vehicle's: their `switching_functions`, `switch_mode`, `switch_is_active`,
    `hold_slides` and `derivative`). u is an input vector or a function of time;
    `breakpoints_s` are times where it has kinks (the integration restarts there). Each tyre
    keeps its mode (off the road, sticking or sliding) between switches: the integration stops
    where a switching function changes sign and restarts with the mode switched (the kernel's
    switching functions and switch, the fixed-step integrator's), so no step spans a lift-off, a
    landing or the start or end of a slide. `t_eval` asks for the states at given times instead
    of at the solver's steps. `switches` lists (time, switch, new mode of its tyre): switch k < n
    is tyre k's contact, n + k its slide (n tyres). The solver finds a switch where its function
    changes sign over a step; `max_step` keeps a step short enough (a quarter of the node's
    millisecond) that it does not hold two of a function's roots, such as a slide's start just
    before a lift-off (the root finder may take either, and the later one loses the slide). A
    slide's end takes the road's rate as the difference of u within the stretch (the secant
    between breakpoints of interpolated samples, as the fixed-step integrator takes it).
    """
    from scipy.integrate import solve_ivp

    n_switches = model.n_switches
    n_tyres = n_switches // 2
    road = list(model.road_columns)
    inputs = u if callable(u) else (lambda _, c=np.asarray(u, float): c)
    x = model.full_state(x0).copy()
    mode = model.modes(x, inputs(0.0))
    t = 0.0
    ends = sorted({float(b) for b in breakpoints_s if 0.0 < b < duration_s} | {duration_s})
    times, states, switches = [np.array([t])], [x[None, :]], []
    wanted = None if t_eval is None else np.asarray(t_eval, float)
    if wanted is not None:
        at_start = wanted[wanted <= 0.0]
        times, states = [at_start], [np.repeat(x[None, :], len(at_start), axis=0)]
    start = 0.0
    for end in ends:
        def slope(time_s, start=start, end=end):
            """Return the road's rate at time_s from u inside [start, end] (one-sided)."""
            step = 1e-6 * (end - start)
            lo, hi = max(start, time_s - step), min(end, time_s + step)
            rows = model.inputs(inputs(hi)) - model.inputs(inputs(lo))
            return np.ascontiguousarray(rows[road] / (hi - lo))

        # A switching function on the other side already where the stretch starts (the road's
        # rate steps at a breakpoint): switch there, as the fixed-step integrator does at a
        # step's start.
        u_t = inputs(t)
        g = model.switching_functions(x, u_t, slope(t), mode)
        for i in range(n_switches):
            if (g[i] > 0.0) != model.switch_is_active(mode, i):
                x = x.copy()
                model.switch_mode(x, u_t, mode, i)
                switches.append((t, i, int(mode[i % n_tyres])))
                g = model.switching_functions(x, u_t, slope(t), mode)
        while t < end:
            events = []
            # The solver asks each switch's event at the same (t, y): one evaluation serves all.
            last = {}

            def switching(time_s, y, m=mode.copy(), last=last):
                key = (time_s, y.tobytes())
                if last.get('key') != key:
                    last['key'] = key
                    last['g'] = model.switching_functions(y, inputs(time_s), slope(time_s), m)
                return last['g']

            for switch in range(n_switches):
                def event(time_s, y, switch=switch):
                    return switching(time_s, y)[switch]
                event.terminal = True
                event.direction = -1.0 if model.switch_is_active(mode, switch) else 1.0
                events.append(event)
            # The solver's steps, or the wanted times in this stretch and its end.
            segment = None if wanted is None else np.append(
                wanted[(wanted > t) & (wanted < end)], end)
            sol = solve_ivp(lambda time_s, y, m=mode.copy(): model.derivative(
                y, inputs(time_s), m), (t, end), x, method='DOP853', rtol=rtol, atol=atol,
                max_step=max_step, events=events, t_eval=segment)
            if not sol.success:
                raise ArithmeticError(f'integration failed at t = {t} s: {sol.message}')
            y = np.asarray(sol.y).reshape(model.n_states, -1).T
            solver_t = np.asarray(sol.t, float)
            for time_s, row in zip(solver_t, y):
                model.hold_slides(row, inputs(time_s), mode)
            keep = slice(1, None) if wanted is None else np.isin(solver_t, wanted)
            times.append(solver_t[keep])
            states.append(y[keep])
            if sol.status == 1:
                # The earliest of the switches the last step found (terminal: each once).
                switch = min((i for i in range(n_switches) if len(sol.t_events[i])),
                             key=lambda i: sol.t_events[i][0])
                t, x = float(sol.t_events[switch][0]), sol.y_events[switch][0].copy()
                model.switch_mode(x, inputs(t), mode, switch)
                switches.append((t, switch, int(mode[switch % n_tyres])))
            else:
                t, x = end, y[-1]
        start = end
    return np.concatenate(times), np.concatenate(states), switches


def small_motion_limit(vehicle: VehicleParameters) -> RollPlaneModel:
    """
    Return the linear model the nonlinear one reduces to in small motion, less its geometric terms.

    The 5-DOF model with the overturning moment (see `geometric_roll_stiffness`): what predicts
    a nonlinear run's spectra and frequencies where a transfer function is needed. A spring or
    damper table enters with its rate at rest (`Table.rate_at_zero`: a damper with different
    bump and rebound, the mean of the two).
    """
    rates = {}
    if vehicle.spring_table:
        rates['spring_rate_n_per_m'] = vehicle.spring_table.rate_at_zero()
    if vehicle.damper_table:
        rates['damping_n_s_per_m'] = vehicle.damper_table.rate_at_zero()
    return RollPlaneModel(vehicle.with_values(**rates),
                          ModelOptions(dof=5, overturning_moment=True))


def run_record(model: NonlinearRollPlaneModel, u, dt_s: float, hold: str = 'foh',
               method: str = 'dop853'):
    """
    Simulate a record of inputs sampled every dt_s from rest at u[0]: (states, event counts).

    The nonlinear counterpart of `physics.stepping.simulate`, with the node's integrator.
    """
    runner = RecordRunner(NonlinearDiscretisation(model, dt_s, hold, method))
    return runner.run(model.static_state(u[0]), u), runner.counts()


class NonlinearOutputs:
    """
    The nonlinear model's outputs by name, as a LinearSystem gives the linear ones.

    `output(x, u, outputs)` for rows of states and inputs (the tyres' modes from the states),
    `output_of(x, u, mode)` for one state in known modes (a stepper's).
    """

    def __init__(self, model: NonlinearRollPlaneModel):
        self.model = model
        self.output_names = _kernel().OUTPUT_NAMES
        self.state_names = STATE_NAMES

    def index(self, name: str) -> int:
        """Return an output's position in `output_names`."""
        return self.output_names.index(name)

    def output_of(self, x, u, mode=None) -> np.ndarray:
        """Return the outputs of one state and input with the tyres in `mode` (None: by x)."""
        k = _kernel()
        y = np.empty(k.N_OUTPUTS)
        mode = np.full(2, k.BY_STATE) if mode is None else np.asarray(mode, np.int64)
        k.outputs(np.asarray(x, float), full_inputs(u), mode,
                  self.model.parameter_vector, np.zeros(N_COORDINATES), np.zeros(k.N_FORCES),
                  np.zeros(N_COORDINATES), y)
        return y

    def output(self, x, u, outputs=None) -> np.ndarray:
        """Return the outputs (all, or the named ones in that order) of rows of x and u."""
        k = _kernel()
        x, u = np.atleast_2d(np.asarray(x, float)), np.atleast_2d(full_inputs(u))
        y = np.empty((len(x), k.N_OUTPUTS))
        k.outputs_of_rows(x, u, self.model.parameter_vector, y)
        if outputs is not None:
            y = y[:, [self.index(name) for name in outputs]]
        return y


class NonlinearDiscretisation(NamedTuple):
    """
    A nonlinear model with its fixed step, input hold and method: what a NonlinearStepper runs.

    `method` is one of INTEGRATION_METHODS (`integration.method`).
    """

    model: object   # NonlinearRollPlaneModel or full_vehicle_nonlinear.NonlinearFullVehicleModel
    dt_s: float
    hold: str
    method: str = 'dop853'

    @property
    def foh(self) -> bool:
        """Return whether the inputs run linearly between samples (else held)."""
        return self.hold == 'foh'


class NonlinearStepper:
    """
    A nonlinear model advanced by fixed steps (the compiled integrator, by `discrete.method`).

    The roll plane's or a full vehicle's (`physics.full_vehicle_nonlinear`), through the model's
    integrator protocol (`integrator_work`, `step_rows`, `counter_names`, `full_state`,
    `inputs`, `modes`). The interface of `physics.stepping.Stepper`: `x`, `u`, `reset`,
    `advance`; and the tyres' `mode`, the event `counters` (lift-offs, landings, time off the
    road) and `rolled_over`, after which `advance` takes no more steps until a reset. With
    `keep_states`, `events` notes each reset and each run of steps with its states (the
    replay's report).
    """

    def __init__(self, discrete: NonlinearDiscretisation, x0, u0=None, keep_states=False):
        model = discrete.model
        self.discrete = discrete
        self._work = model.integrator_work(discrete.method)
        self.counters = np.zeros(len(model.counter_names))
        self.keep_states = keep_states
        self.events = []
        self._none = np.zeros((0, model.n_states))
        self.reset(x0, u0)

    @property
    def model(self) -> NonlinearRollPlaneModel:
        """Return the model being stepped."""
        return self.discrete.model

    def counts(self) -> dict:
        """
        Return the tyre events since the stepper was made, by name.

        Per tyre: `lift_offs_left`, `landings_left`, `airborne_left_s` (time off the road),
        and the same for the right (a full vehicle's per wheel: `lift_offs_front_left`, ...,
        `airborne_front_left_s`); `switches_unresolved` (contact switches a step could not
        place: more than it allows, a graze). Resets do not clear them.
        """
        return {name: (float(v) if name.endswith('_s') else int(v))
                for name, v in zip(self.model.counter_names, self.counters)}

    def reset(self, x0, u0=None):
        """Set the state (its tyre modes from it) and the input at its time."""
        model = self.model
        self.x = np.array(model.full_state(x0), dtype=float)
        self.u = np.zeros(model.n_inputs) if u0 is None else model.inputs(u0).copy()
        self.mode = self.model.modes(self.x, self.u)
        self.rolled_over = False
        if self.keep_states:
            self.events.append(('reset', self.x.copy(), self.u.copy()))

    def jump_to_input(self, u):
        """Keep the state and the tyres' modes, take u as its time's (skipped steps)."""
        self.u = self.model.inputs(u).copy()
        if self.keep_states:
            self.events.append(('reset', self.x.copy(), self.u.copy()))

    def set_discrete(self, discrete: NonlinearDiscretisation):
        """Change the model (new parameters) keeping the state."""
        if discrete.method != self.discrete.method:
            self._work = discrete.model.integrator_work(discrete.method)
        self.discrete = discrete

    def advance(self, inputs):
        """Take one step per row of `inputs` (the input at each step's end); return the state."""
        model = self.model
        rows = model.inputs(inputs).reshape(-1, model.n_inputs)
        if not len(rows):
            return self.x
        states = np.empty((len(rows), model.n_states)) if self.keep_states else self._none
        self.run_rows(rows, states)
        if self.keep_states:
            self.events.append(('rows', rows, states))
        return self.x

    def sample(self):
        """Return the current (x, u) as `advance_sampled` gives a sample."""
        return self.x.copy(), self.u.copy()

    def advance_sampled(self, inputs, rows):
        """Advance as `advance` does; return (x, u) after each of `rows` (indices of `inputs`)."""
        model = self.model
        inputs = model.inputs(inputs).reshape(-1, model.n_inputs)
        states = np.empty((len(inputs), model.n_states))
        self.run_rows(inputs, states)
        if self.keep_states:
            self.events.append(('rows', inputs, states))
        return [(states[row], inputs[row]) for row in rows]

    def run_rows(self, rows, states):
        """
        Step through `rows` (inputs at each step's end), each step's state into `states`.

        `states` has a row per input row, or none. Once rolled over the state stays where it
        went over (the rest of `states` holds it) and the inputs go on.
        """
        taken = 0
        if not self.rolled_over:
            d = self.discrete
            taken = self.model.step_rows(self.x, self.u, rows, d.dt_s, d.foh, self.mode,
                                         self.counters, self._work, states)
            self.rolled_over = taken < len(rows)
        if len(states):
            states[taken:] = self.x
        self.u = rows[-1].copy()

    def output_vector(self, system: NonlinearOutputs) -> np.ndarray:
        """Return the outputs now (the tyres in their current modes)."""
        return system.output_of(self.x, self.u, self.mode)


class RecordRunner:
    """
    Whole-record simulation of a nonlinear model, as `physics.stepping.ModalFilter` runs one.

    `run(x0, u)` returns the states at each input row (x[0] = x0 at u[0]); a run continued from
    its own last state keeps its tyres' modes.
    """

    def __init__(self, discrete: NonlinearDiscretisation):
        self.discrete = discrete
        self._stepper = NonlinearStepper(discrete, discrete.model.static_state())
        self._last = None

    def run(self, x0, u):
        """Return the states at each row of u from x0."""
        model = self.discrete.model
        u = model.inputs(u)
        stepper = self._stepper
        if self._last is None or not np.array_equal(x0, self._last):
            stepper.reset(x0, u[0])
        else:
            stepper.u = u[0].copy()
        states = np.empty((len(u), model.n_states))
        states[0] = stepper.x
        if len(u) > 1:
            stepper.run_rows(u[1:], states[1:])
        self._last = stepper.x.copy()
        return states

    def counts(self) -> dict:
        """Return the tyre events of all runs so far (NonlinearStepper.counts)."""
        return self._stepper.counts()
