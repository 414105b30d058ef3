"""
Nonlinear kinetostatic roll-plane model (Yin 1997, chapter 2).

The sprung mass rests on two linear springs and is located laterally by the Panhard rod, a rigid
two-force link from E on the axle to S on the body. For a lateral force F at the sprung cg, an axle
roll psi and the rod's installation angle, the equilibrium gives the sprung roll theta_s and the
rod angle alpha (Newton iteration on the force and moment balance, as eq. 2.9-2.11). From the
equilibrium path follow the suspension roll centre (the sprung mass's instantaneous centre for a
change of F, on the rod axis at L dalpha/dtheta_s from S) and the roll stiffness (eq. 2.24-2.27).

Frame (REP 103) with its origin at the axle cg: y left, z up, angles positive about +x. F is
positive to the left; a left turn loads the body with F < 0. The rod angle alpha is the elevation
of S over E. Tyres are rigid and there is no damping.
"""

from bisect import bisect_right
from dataclasses import dataclass
import math

import numpy as np

from .parameters import VehicleParameters


class ConvergenceError(RuntimeError):
    """The equilibrium iteration did not converge; no solution is returned."""


def _rot(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def _cross(r, f):
    return r[0] * f[1] - r[1] * f[0]


@dataclass(frozen=True)
class KinetostaticState:
    """Equilibrium at one load, with its roll centre and roll stiffness (SI, REP 103)."""

    lateral_force_n: float
    axle_roll_rad: float
    sprung_roll_rad: float
    rod_angle_rad: float
    rod_force_n: float  # axial, positive in tension
    cg_y_m: float  # relative to the axle cg
    cg_z_m: float
    roll_centre_y_m: float
    roll_centre_z_m: float
    roll_stiffness_nm_per_rad: float
    spring_force_left_n: float  # along the spring axis, positive in compression
    spring_force_right_n: float

    @property
    def roll_centre_below_cg_m(self) -> float:
        """Vertical distance from the roll centre up to the sprung cg."""
        return self.cg_z_m - self.roll_centre_z_m


class KinetostaticModel:
    """Equilibrium solver for one vehicle; free lengths make F = 0 the reference state."""

    def __init__(
        self, params: VehicleParameters, tolerance: float = 1e-11, max_iterations: int = 50
    ):
        self.params = params
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        p = params
        self._s = p.axle_end_sign
        self._weight = p.sprung_mass_kg * p.gravity_m_per_s2
        self._d1 = p.sprung_cg_above_rod_m - p.sprung_cg_above_base_m
        self._free_length = self._free_lengths()

    @property
    def free_lengths_m(self) -> np.ndarray:
        """Return the springs' free lengths (left, right), m."""
        return self._free_length.copy()

    # --- geometry -----------------------------------------------------------------------------
    def _points(self, theta, alpha, psi, offset):
        p, s = self.params, self._s
        e_joint = _rot(psi) @ np.array([s * p.rod_axle_half_track_m, p.rod_above_unsprung_cg_m])
        u = np.array([-s * np.cos(alpha), np.sin(alpha)])
        s_joint = e_joint + p.rod_length_m * u
        body = _rot(theta)
        cg = s_joint + body @ np.array(
            [s * p.rod_body_half_track_m + offset, p.sprung_cg_above_rod_m]
        )
        tops, bottoms = [], []
        for sign in (1.0, -1.0):  # left, right
            tops.append(
                s_joint
                + body
                @ np.array([s * p.rod_body_half_track_m + sign * p.half_spring_track_m, self._d1])
            )
            bottoms.append(_rot(psi) @ np.array([sign * p.half_spring_track_m, 0.0]))
        return e_joint, s_joint, u, cg, tops, bottoms

    def _free_lengths(self):
        """Spring free lengths: the symmetric vehicle rests at theta = 0, alpha = alpha_0."""
        _, s_joint, u, cg, tops, bottoms = self._points(
            0.0, self.params.rod_installation_angle_rad, 0.0, 0.0
        )
        axes = [(t - b) / np.linalg.norm(t - b) for t, b in zip(tops, bottoms)]
        # Unknowns: compression of each spring, rod compression R; forces and moment about the cg.
        a = np.array(
            [
                [axes[0][0], axes[1][0], u[0]],
                [axes[0][1], axes[1][1], u[1]],
                [
                    _cross(tops[0] - cg, axes[0]),
                    _cross(tops[1] - cg, axes[1]),
                    _cross(s_joint - cg, u),
                ],
            ]
        )
        forces = np.linalg.solve(a, np.array([0.0, self._weight, 0.0]))
        k = self.params.spring_rate_n_per_m
        return np.array(
            [np.linalg.norm(t - b) + f / k for t, b, f in zip(tops, bottoms, forces[:2])]
        )

    def _residual(self, z, force, psi):
        """
        Return the force and moment balance at (theta, alpha, R), scaled (`_points`' geometry).

        In plain floats: the Newton iteration and its Jacobian evaluate it thousands of times
        for a roll-centre table, and small numpy arrays would cost most of that time.
        """
        theta, alpha, rod = (float(v) for v in z)
        p, s = self.params, self._s
        cpsi, spsi = math.cos(psi), math.sin(psi)
        a, b = s * p.rod_axle_half_track_m, p.rod_above_unsprung_cg_m
        ux, uy = -s * math.cos(alpha), math.sin(alpha)
        jx = cpsi * a - spsi * b + p.rod_length_m * ux   # the rod's body joint S
        jy = spsi * a + cpsi * b + p.rod_length_m * uy
        ct, st = math.cos(theta), math.sin(theta)

        def on_body(x, y):   # S + R(theta) (x, y), rounded as `_points` rounds it
            return jx + (ct * x - st * y), jy + (st * x + ct * y)

        cgx, cgy = on_body(s * p.rod_body_half_track_m + p.sprung_cg_lateral_offset_m,
                           p.sprung_cg_above_rod_m)
        total_x, total_y = force + rod * ux, -self._weight + rod * uy
        moment = (jx - cgx) * (rod * uy) - (jy - cgy) * (rod * ux)
        for sign, free in zip((1.0, -1.0), self._free_length.tolist()):
            topx, topy = on_body(s * p.rod_body_half_track_m + sign * p.half_spring_track_m,
                                 self._d1)
            dx = topx - cpsi * sign * p.half_spring_track_m
            dy = topy - spsi * sign * p.half_spring_track_m
            length = math.sqrt(dx * dx + dy * dy)
            k = p.spring_rate_n_per_m * (free - length)
            fx, fy = k * dx / length, k * dy / length
            total_x += fx
            total_y += fy
            moment += (topx - cgx) * fy - (topy - cgy) * fx
        scale = self._weight
        return np.array([total_x / scale, total_y / scale,
                         moment / (scale * self.params.rod_length_m)])

    def _jacobian(self, z, force, psi, step=1e-7):
        jac = np.empty((3, 3))
        for i, h in enumerate((step, step, step * self._weight)):
            dz = np.zeros(3)
            dz[i] = h
            jac[:, i] = (
                self._residual(z + dz, force, psi) - self._residual(z - dz, force, psi)
            ) / (2 * h)
        return jac

    # --- solution -----------------------------------------------------------------------------
    def equilibrium(self, force_n, axle_roll_rad=0.0, guess=None):
        """Solve for (theta_s, alpha, R): sprung roll, rod angle, rod compression (Newton)."""
        z = (
            np.array([0.0, self.params.rod_installation_angle_rad, 0.0])
            if guess is None
            else np.array(guess, float)
        )
        for _ in range(self.max_iterations):
            r = self._residual(z, force_n, axle_roll_rad)
            if np.max(np.abs(r)) < self.tolerance:
                return z
            step = np.linalg.solve(self._jacobian(z, force_n, axle_roll_rad), -r)
            # Damp steps that would swing an angle by more than 0.2 rad.
            scale = min(1.0, 0.2 / max(abs(step[0]), abs(step[1]), 1e-300))
            z = z + scale * step
            if not np.all(np.isfinite(z)):
                break
        raise ConvergenceError(
            f'kinetostatic equilibrium did not converge for lateral_force_n = {force_n!r}, '
            f'axle_roll_rad = {axle_roll_rad!r} (residual {np.max(np.abs(r)):.3g} after '
            f'{self.max_iterations} iterations): the load may exceed what the suspension can hold'
        )

    def solve(self, force_n, axle_roll_rad=0.0, guess=None) -> KinetostaticState:
        """Equilibrium and roll-centre/stiffness properties at a lateral force and axle roll."""
        z = self.equilibrium(force_n, axle_roll_rad, guess)
        theta, alpha, rod = z
        p = self.params
        _, s_joint, u, cg, tops, bottoms = self._points(
            theta, alpha, axle_roll_rad, p.sprung_cg_lateral_offset_m
        )
        # Path derivatives from the implicit function theorem: J dz/dF = -dr/dF.
        dr_df = np.array([1.0 / self._weight, 0.0, 0.0])
        dz_df = np.linalg.solve(self._jacobian(z, force_n, axle_roll_rad), -dr_df)
        dtheta_df, dalpha_df = dz_df[0], dz_df[1]
        if abs(dtheta_df) < 1e-300:
            raise ConvergenceError(
                f'roll does not respond to lateral force at lateral_force_n = {force_n!r}'
            )
        dalpha_dtheta = dalpha_df / dtheta_df
        # S moves on a circle about E; the body's instantaneous centre lies on the rod axis at
        # rho from S, with the sign of the rod's lateral direction (E on the right:
        # rho = +L dalpha/dtheta).
        rho = -self._s * p.rod_length_m * dalpha_dtheta
        centre = s_joint - rho * u
        # Lateral cg motion along the path: d(cg_y)/dtheta by a central difference of the solution.
        h = 1.0
        cg_plus = self._cg(force_n + h, axle_roll_rad, z)
        cg_minus = self._cg(force_n - h, axle_roll_rad, z)
        dcgy_dtheta = (cg_plus[0] - cg_minus[0]) / (2 * h * dtheta_df)
        arm = cg[1] - centre[1]
        stiffness = -(1.0 / dtheta_df) * arm - self._weight * dcgy_dtheta
        springs = []
        for top, bottom, free in zip(tops, bottoms, self._free_length):
            springs.append(p.spring_rate_n_per_m * (free - np.linalg.norm(top - bottom)))
        return KinetostaticState(
            lateral_force_n=float(force_n),
            axle_roll_rad=float(axle_roll_rad),
            sprung_roll_rad=float(theta),
            rod_angle_rad=float(alpha),
            rod_force_n=float(-rod),
            cg_y_m=float(cg[0]),
            cg_z_m=float(cg[1]),
            roll_centre_y_m=float(centre[0]),
            roll_centre_z_m=float(centre[1]),
            roll_stiffness_nm_per_rad=float(stiffness),
            spring_force_left_n=float(springs[0]),
            spring_force_right_n=float(springs[1]),
        )

    def _cg(self, force_n, axle_roll_rad, guess):
        theta, alpha, _ = self.equilibrium(force_n, axle_roll_rad, guess)
        return self._points(theta, alpha, axle_roll_rad, self.params.sprung_cg_lateral_offset_m)[3]

    def sweep(self, forces_n, axle_roll_rad=0.0):
        """Solve along lateral forces, each from its neighbour's solution (continuation)."""
        forces_n = np.asarray(forces_n, dtype=float)
        order = np.argsort(np.abs(forces_n), kind='stable')
        states = [None] * len(forces_n)
        guess_pos = guess_neg = None
        for i in order:
            guess = guess_pos if forces_n[i] >= 0 else guess_neg
            st = self.solve(forces_n[i], axle_roll_rad, guess)
            z = (st.sprung_roll_rad, st.rod_angle_rad, -st.rod_force_n)
            if forces_n[i] >= 0:
                guess_pos = z
            if forces_n[i] <= 0:
                guess_neg = z
            states[i] = st
        return states


class RollCentreTable:
    """
    Roll centre (relative to the axle cg) tabulated over lateral force, for run-time lookup.

    The table is solved outward from F = 0 on each side, by continuation, up to `max_force_n` or
    the last force with an equilibrium (beyond it the suspension cannot hold the load), so its
    range [`min_force_n`, `max_force_n`] may be narrower than asked. Cubic interpolation between
    nodes; `max_error_m` is the largest deviation from a direct solve at the midpoints between
    nodes, measured when the table is built. Outside the range the end values are held and
    `clipped` is true.
    """

    def __init__(self, model: KinetostaticModel, max_force_n: float, nodes_per_side: int = 40):
        from scipy.interpolate import CubicSpline

        if not (np.isfinite(max_force_n) and max_force_n > 0):
            raise ValueError(f'max_force_n = {max_force_n!r}: must be positive and finite')
        grid = np.linspace(0.0, max_force_n, nodes_per_side + 1)
        sides = []
        for sign in (-1.0, 1.0):
            states, guess = [], None
            for f in sign * grid:
                try:
                    st = model.solve(f, guess=guess)
                except ConvergenceError:
                    break
                states.append(st)
                guess = (st.sprung_roll_rad, st.rod_angle_rad, -st.rod_force_n)
            sides.append(states)
        states = sides[0][::-1] + sides[1][1:]
        if len(states) < 4:
            raise ConvergenceError('kinetostatic equilibrium found at fewer than 4 table nodes')
        forces = np.array([st.lateral_force_n for st in states])
        centres = np.array([(st.roll_centre_y_m, st.roll_centre_z_m) for st in states])
        self.min_force_n, self.max_force_n = float(forces[0]), float(forces[-1])
        self._spline = CubicSpline(forces, centres, axis=0)
        # The same cubic pieces as plain floats, for the node's one evaluation per tick.
        self._breaks = forces.tolist()
        self._pieces = self._spline.c.transpose(1, 2, 0).tolist()   # [piece][y or z][power]
        # Every midpoint solved too: a table whose midpoints have no equilibrium is refused.
        mid = 0.5 * (forces[1:] + forces[:-1])
        direct = np.array([(st.roll_centre_y_m, st.roll_centre_z_m) for st in model.sweep(mid)])
        self.max_error_m = float(np.max(np.abs(self._spline(mid) - direct)))

    def centres(self, forces_n):
        """Return an n x 2 array of roll centres for n forces, end values held beyond."""
        return self._spline(np.clip(np.asarray(forces_n, float), self.min_force_n,
                                    self.max_force_n))

    def __call__(self, force_n):
        """(y, z, clipped): the roll centre at lateral force `force_n` (N, + to the left)."""
        clipped = not (self.min_force_n <= force_n <= self.max_force_n)
        f = min(max(float(force_n), self.min_force_n), self.max_force_n)
        i = min(max(bisect_right(self._breaks, f) - 1, 0), len(self._pieces) - 1)
        dx = f - self._breaks[i]
        (y3, y2, y1, y0), (z3, z2, z1, z0) = self._pieces[i]
        return ((y3 * dx + y2) * dx + y1) * dx + y0, ((z3 * dx + z2) * dx + z1) * dx + z0, clipped
