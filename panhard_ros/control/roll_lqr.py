"""
An anti-roll controller designed from the linear model: LQR on a state estimate from sensors.

The design plant is the linear 5-DOF model with the overturning moment (the nonlinear model's
small-motion limit) and the anti-roll actuator's first-order lag, its command held over each
control period (the actuator holds each command). The LQR weights follow Bryson's rule: the
sprung roll, the sprung mass's lateral acceleration and the moment, each over the largest value
accepted for it. The controller reads only what a vehicle's sensors give: an IMU on the body
(roll rate, lateral and vertical specific force, at its mounting point) and the two suspension
deflections; a steady-state Kalman filter estimates the state, and the vehicle's lateral
acceleration as a random walk, from them. All in SI units, deviations from the vehicle at rest.
"""

from typing import NamedTuple

import numpy as np
from scipy.linalg import expm, solve_discrete_are

from ..physics.parameters import ModelOptions
from ..physics.roll_plane import ANTI_ROLL_MOMENT, LATERAL_ACCELERATION, RollPlaneModel

# What the controller reads, in this order.
MEASUREMENTS = ('roll_rate_rad_per_s', 'specific_force_y_m_per_s2', 'specific_force_z_m_per_s2',
                'spring_compression_left_m', 'spring_compression_right_m')


class Weights(NamedTuple):
    """Bryson's rule: each quantity over the largest value accepted for it (SI)."""

    sprung_roll_rad: float = np.radians(1.0)
    sprung_lateral_acceleration_m_per_s2: float = 2.0
    moment_n_m: float = 40000.0


class Noise(NamedTuple):
    """The Kalman filter's assumptions: sensor noise and how fast the unknowns wander (SI)."""

    roll_rate_rad_per_s: float = 0.002
    specific_force_m_per_s2: float = 0.05
    deflection_m: float = 0.001
    lateral_acceleration_m_per_s2_per_sqrt_s: float = 3.0
    state_per_sqrt_s: float = 1e-3


def _discretise(a, b, period_s):
    """Zero-order-hold discretisation of x' = a x + b u over `period_s`."""
    n, m = b.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = a, b
    e = expm(block * period_s)
    return e[:n, :n], e[:n, n:]


class RollController:
    """
    The designed controller: `gain` (LQR), `kalman_gain`, and the estimate it steps.

    `command(measurement)` takes the MEASUREMENTS at a period's start (the vertical specific
    force less g) and returns the moment to hold over the period. The first measurement is
    taken as the vehicle at rest: the sensors are zeroed on it, as a vehicle's are at start.
    """

    def __init__(self, vehicle, period_s: float, time_constant_s: float, limit_n_m: float,
                 weights: Weights = Weights(), noise: Noise = Noise(),
                 imu_mount_m=(0.0, 0.0, 0.0)):
        model = RollPlaneModel(vehicle, ModelOptions(dof=5, overturning_moment=True))
        self.model, self.period_s, self.limit_n_m = model, float(period_s), float(limit_n_m)
        # The IMU's mounting point from the sprung cg, body axes (imu.mount_x_m, _y_m, _z_m).
        self.imu_mount_m = np.array(imu_mount_m, float)
        system = model.system
        n = model.n_states
        tau = max(float(time_constant_s), 1e-4)
        # z = [x, applied moment, lateral acceleration]; the input is the commanded moment.
        a = np.zeros((n + 2, n + 2))
        a[:n, :n] = model.a
        a[:n, n] = model.b[:, ANTI_ROLL_MOMENT]
        a[:n, n + 1] = model.b[:, LATERAL_ACCELERATION]
        a[n, n] = -1.0 / tau
        b = np.zeros((n + 2, 1))
        b[n, 0] = 1.0 / tau
        self.a_d, self.b_d = _discretise(a, b, self.period_s)

        def row(name):
            """Return an output's row on z: the state part, the moment's and a_y's columns."""
            i = system.index(name)
            return np.concatenate([system.c[i], [system.d[i, ANTI_ROLL_MOMENT],
                                                 system.d[i, LATERAL_ACCELERATION]]])
        g = vehicle.gravity_m_per_s2
        roll, ay, az = (row('sprung_roll_rad'), row('sprung_ay_m_per_s2'),
                        row('sprung_az_m_per_s2'))
        rate = row('sprung_vroll_rate_rad_per_s')
        roll_acceleration = row('sprung_aroll_rad_per_s2')
        compressions = []
        for side in ('left', 'right'):
            element = model.elements[f'spring_{side}']
            compressions.append(np.concatenate([element.q_row, np.zeros(n // 2 + 2)]))
        # The IMU in body axes, small angles, at the lever (y_m, z_m) from the cg (alpha x r; the
        # lever along x adds nothing to a roll): f_y = a_y,cg - z_m alpha + g roll,
        # f_z - g = a_z,cg + y_m alpha (engine.imu.strapdown_reading, linearised).
        _, mount_y, mount_z = self.imu_mount_m
        self.c = np.vstack([rate, ay - mount_z * roll_acceleration + g * roll,
                            az + mount_y * roll_acceleration, *compressions])
        # LQR on [x, applied moment] (a_y cannot be steered).
        ap, bp = self.a_d[:n + 1, :n + 1], self.b_d[:n + 1]
        cost = np.vstack([roll[:n + 1] / weights.sprung_roll_rad,
                          ay[:n + 1] / weights.sprung_lateral_acceleration_m_per_s2])
        q = cost.T @ cost
        r = np.array([[1.0 / weights.moment_n_m ** 2]])
        p = solve_discrete_are(ap, bp, q, r)
        self.gain = np.linalg.solve(r + bp.T @ p @ bp, bp.T @ p @ ap)
        # The steady-state Kalman filter (the estimate after each measurement).
        w = np.full(n + 2, (noise.state_per_sqrt_s ** 2) * self.period_s)
        w[n] = 0.0
        w[n + 1] = noise.lateral_acceleration_m_per_s2_per_sqrt_s ** 2 * self.period_s
        v = np.array([noise.roll_rate_rad_per_s, noise.specific_force_m_per_s2,
                      noise.specific_force_m_per_s2, noise.deflection_m, noise.deflection_m])
        sensor = np.diag(v ** 2)
        prior = solve_discrete_are(self.a_d.T, self.c.T, np.diag(w), sensor)
        self.kalman_gain = prior @ self.c.T @ np.linalg.inv(self.c @ prior @ self.c.T + sensor)
        self.closed_loop_eigenvalues = np.linalg.eigvals(ap - bp @ self.gain)
        self.reset()

    def reset(self):
        """Start from the vehicle at rest; the next measurement zeroes the sensors."""
        self.estimate = np.zeros(self.a_d.shape[0])
        self.last_command_n_m = 0.0
        self.zero = None

    def command(self, measurement) -> float:
        """Update the estimate with the MEASUREMENTS now; return the moment to hold (N m)."""
        measurement = np.asarray(measurement, float)
        if self.zero is None:
            self.zero = measurement.copy()
        predicted = self.a_d @ self.estimate + self.b_d[:, 0] * self.last_command_n_m
        self.estimate = predicted + self.kalman_gain @ (measurement - self.zero
                                                        - self.c @ predicted)
        moment = float(-(self.gain @ self.estimate[:-1])[0])
        self.last_command_n_m = min(max(moment, -self.limit_n_m), self.limit_n_m)
        return self.last_command_n_m
