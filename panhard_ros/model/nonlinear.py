"""
Nonlinear roll-plane model: the 5-DOF rigid-rod vehicle at any angle, without linearisation.

The geometry is chapter 2's (the kinetostatic model's points): the Panhard rod a rigid link of
length L from E on the axle to S on the body, the body placed from S, the springs and dampers
along their own axes between their body and axle points (the springs preloaded so that the
nominal pose is the static equilibrium), gravity on each mass where it is. Tyres are unilateral
point contacts rigidly attached to the axle at road level under each wheel: the vertical force is
k_t times the compression plus c_t times its rate, never below zero; a wheel off the road carries
no vertical and no lateral force. The overturning moment and the springs' geometric stiffness come
out by themselves.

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

from typing import NamedTuple, Optional

import numpy as np

from .kinetostatics import KinetostaticModel
from .parameters import VehicleParameters
from .roll_plane import (
    LATERAL_ACCELERATION,
    N_INPUTS,
    RATE_LEFT,
    RATE_RIGHT,
    ROAD_LEFT,
    ROAD_RIGHT,
)

COORDINATE_NAMES = ('unsprung_y_m', 'unsprung_z_m', 'unsprung_roll_rad', 'rod_angle_rad',
                    'sprung_roll_rad')
N_COORDINATES = len(COORDINATE_NAMES)
Y_U, Z_U, ROLL_U, ROD_ANGLE, ROLL_S = range(N_COORDINATES)
STATE_NAMES = (COORDINATE_NAMES + tuple(f'{name}_rate' for name in COORDINATE_NAMES)
               + ('tyre_anchor_left_y_m', 'tyre_anchor_right_y_m'))
N_STATES = len(STATE_NAMES)
ANCHORS = slice(2 * N_COORDINATES, N_STATES)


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

    def _sprung_cg_quadratic(self, q, qd):
        """Return the part of the sprung cg's acceleration quadratic in the velocities."""
        s, length = self._s, self.params.rod_length_m
        alpha = q[ROD_ANGLE]
        return -(qd[ROLL_U] ** 2 * _rotate(q[ROLL_U], self._e_local)
                 + qd[ROD_ANGLE] ** 2 * length * np.array([-s * np.cos(alpha), np.sin(alpha)])
                 + qd[ROLL_S] ** 2 * _rotate(q[ROLL_S], self._cg_local))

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

    def _element(self, q, qd, top_local, bottom_local):
        """Length, its rate, the unit axis (bottom to top) and the relative Jacobian."""
        top, bottom = self.body_point(q, top_local), self.axle_point(q, bottom_local)
        d = top.position - bottom.position
        length = float(np.hypot(d[0], d[1]))
        axis = d / length
        jac = top.jacobian - bottom.jacobian
        return length, float(axis @ (jac @ qd)), axis, jac

    def forces(self, x, u) -> Forces:
        """Return the elements' forces in state x under inputs u."""
        return self._forces_and_q(x, u)[0]

    def _state(self, x):
        """Return (q, q', anchors) of x; a state of [q, q'] only has the anchors at rest."""
        x = np.asarray(x, float)
        anchors = x[ANCHORS] if len(x) == N_STATES else self.rest_anchors_m
        return x[:N_COORDINATES], x[N_COORDINATES:2 * N_COORDINATES], anchors

    def _forces_and_q(self, x, u):
        p = self.params
        q, qd, anchors = self._state(x)
        generalised = np.zeros(N_COORDINATES)
        spring, damper = np.zeros(2), np.zeros(2)
        for i in range(2):
            length, rate, axis, jac = self._element(q, qd, self._spring_top[i],
                                                    self._spring_bottom[i])
            spring[i] = p.spring_rate_n_per_m * (self.spring_free_length_m[i] - length)
            generalised += jac.T @ (spring[i] * axis)
            length, rate, axis, jac = self._element(q, qd, self._damper_top[i],
                                                    self._damper_bottom[i])
            damper[i] = -p.damping_n_s_per_m * rate
            generalised += jac.T @ (damper[i] * axis)
        vertical, lateral, contact = np.zeros(2), np.zeros(2), np.zeros(2, bool)
        for i, (road, rate) in enumerate(((ROAD_LEFT, RATE_LEFT), (ROAD_RIGHT, RATE_RIGHT))):
            point = self.axle_point(q, self._contact[i])
            velocity = point.jacobian @ qd
            compression = u[road] - point.position[1] + self.tyre_free_compression_m[i]
            force = (p.tyre_vertical_stiffness_n_per_m * compression
                     + p.tyre_vertical_damping_n_s_per_m * (u[rate] - velocity[1]))
            if compression > 0.0 and force > 0.0:
                contact[i] = True
                vertical[i] = force
                slip = point.position[0] - anchors[i]
                lateral[i] = -(p.tyre_lateral_stiffness_n_per_m * slip
                               + p.tyre_lateral_damping_n_s_per_m * velocity[0])
                generalised += point.jacobian.T @ np.array([lateral[i], vertical[i]])
        # Gravity and the d'Alembert force of the vehicle's lateral acceleration.
        a_y = u[LATERAL_ACCELERATION]
        generalised += self.sprung_cg(q).jacobian.T @ (
            p.sprung_mass_kg * np.array([-a_y, -self._g]))
        generalised[Y_U] -= p.unsprung_mass_kg * a_y
        generalised[Z_U] -= p.unsprung_mass_kg * self._g
        return Forces(spring, damper, vertical, lateral, contact), generalised

    def generalised_forces(self, x, u, sprung_force_n=(0.0, 0.0)) -> np.ndarray:
        """Return Q(q, q', u), with an optional extra force (y, z) at the sprung cg."""
        q = self._state(x)[0]
        generalised = self._forces_and_q(x, u)[1]
        if np.any(sprung_force_n):
            generalised = generalised + self.sprung_cg(q).jacobian.T @ np.asarray(sprung_force_n)
        return generalised

    # --- dynamics -------------------------------------------------------------------------------
    def accelerations(self, x, u) -> np.ndarray:
        """Return q'' in state x under inputs u."""
        return self._rates(x, u)[0]

    def _rates(self, x, u):
        q, qd, _ = self._state(x)
        forces, generalised = self._forces_and_q(x, u)
        jg = self.sprung_cg(q).jacobian
        rhs = generalised - self.params.sprung_mass_kg * jg.T @ self._sprung_cg_quadratic(q, qd)
        # An anchor follows its contact point while the tyre is off the road.
        anchor_rates = np.array([0.0 if forces.in_contact[i] else
                                 (self.axle_point(q, self._contact[i]).jacobian @ qd)[0]
                                 for i in range(2)])
        return np.linalg.solve(self.mass_matrix(q), rhs), anchor_rates

    def derivative(self, x, u) -> np.ndarray:
        """Return x' = [q', q'', the anchors' rates] (a full state)."""
        accelerations, anchor_rates = self._rates(x, u)
        return np.concatenate([self._state(x)[1], accelerations, anchor_rates])

    def energy(self, x, u=None) -> float:
        """Return the kinetic, elastic and gravitational energy of x in J, on the road of u."""
        p = self.params
        u = np.zeros(N_INPUTS) if u is None else u
        q, qd, anchors = self._state(x)
        kinetic = 0.5 * qd @ self.mass_matrix(q) @ qd
        elastic = 0.0
        for i in range(2):
            length = self._element(q, qd, self._spring_top[i], self._spring_bottom[i])[0]
            elastic += 0.5 * p.spring_rate_n_per_m * (self.spring_free_length_m[i] - length) ** 2
            point = self.axle_point(q, self._contact[i])
            compression = u[(ROAD_LEFT, ROAD_RIGHT)[i]] - point.position[1] \
                + self.tyre_free_compression_m[i]
            if compression > 0.0:
                elastic += 0.5 * p.tyre_vertical_stiffness_n_per_m * compression ** 2
            # The lateral deflection's energy, held while the tyre is off the road.
            slip = point.position[0] - anchors[i]
            elastic += 0.5 * p.tyre_lateral_stiffness_n_per_m * slip ** 2
        gravity = self._g * (p.sprung_mass_kg * self.sprung_cg(q).position[1]
                             + p.unsprung_mass_kg * q[Z_U])
        return float(kinetic + elastic + gravity)

    def tyre_compression(self, x, u, side: int) -> float:
        """Return a tyre's compression (m; < 0: off the road by as much); side 0 left, 1 right."""
        point = self.axle_point(self._state(x)[0], self._contact[side])
        return float(u[(ROAD_LEFT, ROAD_RIGHT)[side]] - point.position[1]
                     + self.tyre_free_compression_m[side])

    def simulate(self, x0, u, duration_s: float, rtol=1e-11, atol=1e-12, max_step=2e-3):
        """
        Integrate from x0 under constant inputs u for `duration_s`: (times, states (n, 12)).

        scipy's DOP853, stopped at every lift-off and landing (the contact forces switch there)
        and restarted just past it, so that no step spans a switch.
        """
        from scipy.integrate import solve_ivp

        u = np.asarray(u, float)
        t, x = 0.0, np.asarray(x0, float)
        times, states = [np.array([t])], [x[None, :]]
        while t < duration_s:
            events = []
            for side in range(2):
                off = self.tyre_compression(x, u, side) < 0.0

                def event(_, y, side=side):
                    return self.tyre_compression(y, u, side)
                event.terminal = True
                event.direction = 1.0 if off else -1.0   # the next switch: landing or lift-off
                events.append(event)
            sol = solve_ivp(lambda _, y: self.derivative(y, u), (t, duration_s), x,
                            method='DOP853', rtol=rtol, atol=atol, max_step=max_step,
                            events=events)
            if not sol.success:
                raise ArithmeticError(f'integration failed at t = {t} s: {sol.message}')
            times.append(sol.t[1:])
            states.append(sol.y.T[1:])
            t, x = float(sol.t[-1]), sol.y[:, -1]
            if sol.status == 0:
                break
            # Clear of the switch by one explicit step of SWITCH_STEP_S (its error is of the
            # order of the acceleration times its square: 1e-16 m), so that the restart does
            # not find it again.
            x = x + self.SWITCH_STEP_S * self.derivative(x, u)
            t += self.SWITCH_STEP_S
        return np.concatenate(times), np.concatenate(states)

    SWITCH_STEP_S = 1e-9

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

        u = np.zeros(N_INPUTS) if u is None else np.asarray(u, float)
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

        solution = root(residual, q0[free], method='hybr', tol=tolerance * 1e-2)
        q = q0.copy()
        q[free] = solution.x
        # (hybr may report no progress once the residual is at round-off: the residual decides.)
        if np.max(np.abs(residual(solution.x))) > tolerance:
            raise ArithmeticError(f'nonlinear static equilibrium not found: {solution.message}')
        return q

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
        lengths = [self._element(q, np.zeros(N_COORDINATES), self._spring_top[i],
                                 self._spring_bottom[i])[0] for i in range(2)]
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
