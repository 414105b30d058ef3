"""
The example controller in the loop, offline: passive against active on the same inputs.

The vehicle (the nonlinear model by default) is stepped period by period as sim_node does in
lockstep: at each period's start the controller reads the sensors (an IMU on the body, at the
sprung cg unless placed elsewhere, and the suspension deflections, exact: the estimate has to
come from them), its command is held
over the period through the anti-roll actuator's lag, rate and limit (engine.actuators). The
passive vehicle runs the same inputs with the actuator off. ROS-free and deterministic.
"""

from typing import NamedTuple

import numpy as np

from .roll_lqr import RollController
from ..analysis.metrics import RunMetrics
from ..engine.actuators import Actuation, ActuatorSettings
from ..engine.imu import roll_plane_reading, SPRUNG_KINEMATICS, strapdown_reading
from ..engine.session import build_model
from ..excitation.scenarios import ExcitationSource, ScenarioSettings
from ..physics.drawing import spring_compressions
from ..physics.parameters import ModelOptions
from ..physics.roll_plane import ANTI_ROLL_MOMENT, N_EXCITATION_INPUTS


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
    """
    A run's step grid (s, from the first step), outputs (rows of `names`), moments (N m).

    With the states and inputs at each step (`states`, `inputs`: a `panhard_ros.Run` of them).
    """

    grid_s: np.ndarray
    outputs: np.ndarray
    names: tuple
    moment_n_m: np.ndarray
    states: np.ndarray
    inputs: np.ndarray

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
    actuators = actuators or default_actuators()
    controller = (RollController(vehicle, period_s, actuators.anti_roll_time_constant_s,
                                 actuators.anti_roll_moment_limit_n_m, imu_mount_m=designed)
                  if active else None)
    grid, u = source.model_inputs(duration_s, step_s)
    return simulate_inputs(vehicle, grid, u, controller, options, step_s, period_s, actuators,
                           imu_mount_m)


def default_actuators() -> ActuatorSettings:
    """Return the anti-roll actuator on, with its parameters' defaults (lag, rate, limit)."""
    return ActuatorSettings.from_parameters({'actuator.anti_roll_enabled': True})


def simulate_inputs(vehicle, grid, u, controller, options: ModelOptions, step_s: float,
                    period_s: float, actuators: ActuatorSettings,
                    imu_mount_m=(0.0, 0.0, 0.0), method: str = 'dop853') -> Run:
    """
    Step the inputs `u` on `grid` with `controller` (None: passive) closing the loop.

    A nonlinear model steps by `method` (`integration.method`).

    Each period's start the controller's `command(measurements)` (MEASUREMENTS of the sensors
    then) gives the anti-roll moment, held over the period through the actuator's dynamics.
    """
    built = build_model(vehicle, options, step_s, 'foh', 19.6, actuators, method)
    model = built.model
    per_period = int(round(period_s / step_s))
    stepper = built.stepper(model.static_state(u[0]))
    actuation = Actuation(actuators, step_s)
    names = built.names
    first = stepper.sample()
    rows_y, moments = [], []
    rows_x, rows_u = [], []
    y = dict(zip(names, built.output_of_state(first).tolist()))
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
            rows_x.append(built.state_of_sample(state))
        rows_u.append(rows)
        moments.extend(rows[:, ANTI_ROLL_MOMENT])
        y = dict(zip(names, rows_y[-1].tolist()))
    return Run(grid[1:], np.array(rows_y), tuple(names), np.array(moments), np.array(rows_x),
               np.vstack(rows_u))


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
    metrics = RunMetrics(1.0 / fs_hz)
    metrics.add_outputs(column)
    f = metrics.figures()
    relative_rate = (column['sprung_vroll_rate_rad_per_s']
                     - column['unsprung_vroll_rate_rad_per_s'])
    power = np.abs(moment * relative_rate)
    return Figures(f['sprung_roll_peak_deg'], f['sprung_roll_rms_deg'],
                   f['peak_abs_load_transfer_ratio'], f['iso2631_lateral_Wd_rms_m_per_s2'],
                   float(np.abs(moment).max() / 1e3), float(power.max() / 1e3),
                   float(power.mean() / 1e3))
