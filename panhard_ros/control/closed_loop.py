"""
The example controller in the loop, offline: passive against active on the same inputs.

The vehicle (the nonlinear model by default) is stepped period by period as sim_node does in
lockstep: at each period's start the controller reads the sensors (an IMU on the body, at the
sprung cg unless placed elsewhere, and the suspension deflections, exact: the estimate has to
come from them), its command is held
over the period through the anti-roll actuator's lag, rate and limit (model.actuators). The
passive vehicle runs the same inputs with the actuator off. ROS-free and deterministic.
"""

import math
from typing import NamedTuple

import numpy as np

from .roll_lqr import RollController
from ..analysis.ride import WeightedSignal
from ..engine.actuators import Actuation, ActuatorSettings
from ..engine.imu import roll_plane_reading, SPRUNG_KINEMATICS, strapdown_reading
from ..engine.session import build_model
from ..excitation.scenarios import ExcitationSource, ScenarioSettings
from ..physics.drawing import spring_compressions
from ..physics.parameters import ModelOptions
from ..physics.roll_plane import ANTI_ROLL_MOMENT, load_transfer_ratio, N_EXCITATION_INPUTS


class Figures(NamedTuple):
    """One run's figures: roll, load transfer, ride, and what the actuator did."""

    peak_roll_deg: float
    rms_roll_deg: float
    peak_abs_ltr: float
    iso2631_lateral_wd_rms_m_per_s2: float
    peak_moment_kn_m: float
    peak_power_kw: float
    mean_power_kw: float


def measure(model, y, imu_mount_m=(0.0, 0.0, 0.0)) -> np.ndarray:
    """
    Return the controller's MEASUREMENTS from the named outputs `y`: what its sensors read.

    The IMU is at `imu_mount_m` from the sprung cg (body axes).
    """
    kinematics = [y[name] for name in SPRUNG_KINEMATICS]
    g = model.params.gravity_m_per_s2
    rate, force_y, force_z = roll_plane_reading(
        *strapdown_reading(kinematics, np.asarray(imu_mount_m, float), g))
    left, right = spring_compressions(model, y)
    return np.array([rate, force_y, force_z - g, left, right])


class Run(NamedTuple):
    """A run's step grid (s, from the first step), outputs (rows of `names`), moments (N m)."""

    grid_s: np.ndarray
    outputs: np.ndarray
    names: tuple
    moment_n_m: np.ndarray

    def column(self, name: str) -> np.ndarray:
        """Return one output over the run."""
        return self.outputs[:, self.names.index(name)]


def simulate(vehicle, source: ExcitationSource, duration_s: float, active: bool,
             options: ModelOptions = ModelOptions(kind='nonlinear'), step_s: float = 0.001,
             period_s: float = 0.01, actuators: ActuatorSettings = None,
             imu_mount_m=(0.0, 0.0, 0.0), designed_for_mount_m=None) -> Run:
    """
    Run `source`'s inputs passive (`active` False) or with the example controller in the loop.

    `actuators` are the anti-roll actuator's settings (default: its parameters' defaults). The
    IMU is at `imu_mount_m` from the sprung cg; the controller is designed for
    `designed_for_mount_m` (None: where the IMU is).
    """
    designed = imu_mount_m if designed_for_mount_m is None else designed_for_mount_m
    actuators = actuators or ActuatorSettings.from_parameters({'actuator.anti_roll_enabled':
                                                               True})
    built = build_model(vehicle, options, step_s, 'foh', 19.6, actuators)
    model = built.model
    grid, u = source.model_inputs(duration_s, step_s)
    per_period = int(round(period_s / step_s))
    stepper = built.stepper(model.static_state(u[0]))
    actuation = Actuation(actuators, step_s)
    controller = (RollController(vehicle, period_s, actuators.anti_roll_time_constant_s,
                                 actuators.anti_roll_moment_limit_n_m, imu_mount_m=designed)
                  if active else None)
    names = built.names
    rows_y, moments = [], []
    y = dict(zip(names, built.output_of_state(stepper.sample()).tolist()))
    for start in range(0, len(grid) - 1, per_period):
        if controller is not None:
            moment = controller.command(measure(model, y, imu_mount_m))
            actuation.commands['anti_roll'].add(grid[start], [moment])
        stop = min(start + per_period, len(grid) - 1)
        rows = u[start + 1:stop + 1].copy()
        for j in range(len(rows)):
            rows[j, N_EXCITATION_INPUTS:] = actuation.step(grid[start + j])
        samples = stepper.advance_sampled(rows, range(len(rows)))
        for state in samples:
            rows_y.append(built.output_of_state(state))
        moments.extend(rows[:, ANTI_ROLL_MOMENT])
        y = dict(zip(names, rows_y[-1].tolist()))
    return Run(grid[1:], np.array(rows_y), tuple(names), np.array(moments))


def run(vehicle, scenario: str, duration_s: float, active: bool, kind: str = 'nonlinear',
        step_s: float = 0.001, period_s: float = 0.01, seed: int = 0,
        actuators: ActuatorSettings = None, imu_mount_m=(0.0, 0.0, 0.0),
        designed_for_mount_m=None) -> Figures:
    """Run a named scenario passive or active (see `simulate`); return its Figures."""
    source = ExcitationSource(ScenarioSettings(scenario=scenario, duration_s=duration_s,
                                               seed=seed))
    result = simulate(vehicle, source, duration_s, active, ModelOptions(kind=kind), step_s,
                      period_s, actuators, imu_mount_m, designed_for_mount_m)
    return figures(result.outputs, result.names, result.moment_n_m, 1.0 / step_s)


def figures(y, names, moment, fs_hz) -> Figures:
    """Return the Figures of a run's outputs (rows of `names`) and applied moments (N m)."""
    column = {name: y[:, i] for i, name in enumerate(names)}
    roll = np.degrees(column['sprung_roll_rad'])
    ltr = load_transfer_ratio(column['tyre_left'], column['tyre_right'])
    ride = WeightedSignal('Wd', fs_hz)
    ride.add(column['sprung_ay_m_per_s2'])
    relative_rate = (column['sprung_vroll_rate_rad_per_s']
                     - column['unsprung_vroll_rate_rad_per_s'])
    power = np.abs(moment * relative_rate)
    return Figures(float(np.abs(roll).max()), float(math.sqrt(np.mean(roll ** 2))),
                   float(np.abs(ltr).max()), float(ride.figures.rms), float(np.abs(moment).max()
                                                                            / 1e3),
                   float(power.max() / 1e3), float(power.mean() / 1e3))
