"""
The Python API's offline runs: a vehicle by name, and one `simulate` for every model kind.

`load_vehicle` reads a shipped vehicle (config/) or a parameters file; `simulate` runs it over a
named scenario or an input record, with the linear (5- or 9-DOF) or the nonlinear model, open
loop or with a controller closing the loop through the anti-roll actuator, and returns one
labelled `Run`. The models, their discretisation and the whole-record runners are the ones
sim_node and the replay step (`engine.session.build_model`): the same states to the bit.
"""

from typing import NamedTuple

import numpy as np

from .control.closed_loop import default_actuators, simulate_inputs
from .control.roll_lqr import RollController
from .engine.acceptance import InputLimits
from .engine.actuators import ActuatorSettings
from .engine.clocked import track_on_grid
from .engine.session import build_model
from .excitation.scenarios import ExcitationSource, SCENARIOS, ScenarioSettings
from .excitation.wheelbase import wheel_inputs
from .physics.full_vehicle import input_names, LATERAL_ACCELERATION_INPUT
from .physics.full_vehicle_parameters import FullVehicleParameters, load_vehicle_file
from .physics.parameters import ModelOptions, ParameterError
from .physics.parameters import VehicleParameters
from .physics.roll_plane import full_inputs, N_EXCITATION_INPUTS, N_INPUTS
from .resources import vehicle_config
from .run import FullVehicleRun, Run

MODEL_KINDS = ('linear', 'nonlinear')


class Vehicle(NamedTuple):
    """
    A vehicle as its parameters file gives it.

    Attributes
    ----------
    parameters : VehicleParameters or FullVehicleParameters
        Masses, inertias, geometry, suspension and tyres (SI, REP 103): a roll plane's, or a
        full vehicle's (its axles, bogies and payloads; `physics.full_vehicle_parameters`).
    options : ModelOptions
        The file's `model` section (kind, DOF, overturning moment): `simulate`'s linear model.
    name : str
        The file's stem (`highway_bus`) or path.

    """

    parameters: VehicleParameters
    options: ModelOptions
    name: str


def load_vehicle(name_or_path) -> Vehicle:
    """
    Load a vehicle: a shipped config by name, or a parameters file.

    Parameters
    ----------
    name_or_path : str or path-like
        A name in the package's config/ (`highway_bus`, `highway_bus_offset_payload`,
        `heavy_truck`, `heavy_truck_offset_payload`, the full vehicles `three_axle_truck` and
        `three_axle_truck_load_a` / `_b` / `_e`; `.yaml` optional), or the path of a ROS 2
        parameters file or a plain `{vehicle: ..., model: ...}` YAML.

    Returns
    -------
    Vehicle
        Its parameters, validated, and its model options.

    Raises
    ------
    FileNotFoundError
        No such file, nor a shipped config by that name (the message lists them).
    ParameterError
        A value out of its range, of the wrong type, or unknown, named with the file.

    Examples
    --------
    >>> import panhard_ros
    >>> bus = panhard_ros.load_vehicle('highway_bus')
    >>> round(bus.parameters.sprung_mass_kg)
    14111

    """
    path = vehicle_config(str(name_or_path))
    parameters, options = load_vehicle_file(path)
    stem = path.stem
    return Vehicle(parameters, options, stem if path.parent.name == 'config' else str(path))


def simulate(vehicle, scenario_or_inputs, *, model='linear', duration_s=None, step_s=1e-3,
             hold='foh', method='dop853', actuators=None, controller=None, period_s=0.01,
             imu_mount_m=(0.0, 0.0, 0.0), seed=0, speed_m_per_s=None) -> Run:
    """
    Simulate a vehicle over a scenario or an input record, from rest, offline.

    Parameters
    ----------
    vehicle : Vehicle, VehicleParameters or str
        What `load_vehicle` returns, bare parameters, or a name or path for it.
    scenario_or_inputs : str, ScenarioSettings or array_like
        A scenario by name (`excitation.scenarios.SCENARIOS`: `lane_change`, `pothole`, ...),
        its settings, or the inputs sampled every `step_s`, shape (n, 5) or (n, 10): road left
        and right (m), their rates (m/s), lateral acceleration (m/s^2, + left), and the
        actuators' applied values (`physics.roll_plane.INPUT_NAMES`).
    model : {'linear', 'nonlinear'} or ModelOptions, optional
        'linear': the vehicle's linear model (its file's DOF and overturning moment);
        'nonlinear': the 5-DOF model at any angle with tyres that lift and slide (a full
        vehicle: `physics.full_vehicle_nonlinear`, the same physics on every axle).
    duration_s : float, optional
        Scenario time simulated, s (a scenario: required; an input record: its length).
    step_s : float, optional
        The fixed step, s (sim_node's `integration.step_s`).
    hold : {'foh', 'zoh'}, optional
        Inputs between samples: linear (first-order hold) or held.
    method : {'dop853', 'rk4'}, optional
        A nonlinear model's fixed-step method (sim_node's `integration.method`): DOP853's
        8th order, or the classical 4th-order Runge-Kutta, about three times faster (its error
        against DOP853 in doc/nonlinear.md). The linear models step exactly, by either.
    actuators : ActuatorSettings or dict, optional
        The anti-roll actuator's settings (`actuator.*` parameters by name) for `controller`;
        default: on, with its parameters' defaults.
    controller : None, 'roll_lqr' or object, optional
        Closes the loop every `period_s`: an object whose `command(measurements)` takes
        `control.closed_loop.MEASUREMENTS` and returns the anti-roll moment (N m), or
        'roll_lqr' for the example LQR designed for this vehicle. None: open loop.
    period_s : float, optional
        The controller's period, s (a whole number of steps).
    imu_mount_m : sequence of 3 floats, optional
        The IMU's place from the sprung cg (body axes, m): the closed loop's sensor and the
        Run's `imu_*` outputs.
    seed : int, optional
        The random road's seed (scenarios by name).
    speed_m_per_s : float, optional
        A full vehicle over a scenario: its speed, m/s, for the wheelbase delay of the
        scenario's two tracks under the axles behind the front one (default: the scenario's
        `pothole.speed_m_per_s` for a pothole, else its `road.speed_m_per_s`).

    Returns
    -------
    Run
        n = duration_s / step_s + 1 steps from time 0 (rest under the first inputs); for a
        full vehicle a `FullVehicleRun` (linear or nonlinear, open loop: `inputs` as
        (n, n_inputs) rows of
        `physics.full_vehicle.input_names`, or a scenario under its front wheels; a pothole
        with the seeds' `pothole_wheels` I, III or V under those wheels at once).

    Examples
    --------
    >>> import panhard_ros
    >>> bus = panhard_ros.load_vehicle('highway_bus')
    >>> run = panhard_ros.simulate(bus, 'lane_change', model='nonlinear', duration_s=5.0)
    >>> f'{run.figures()["sprung_roll_peak_deg"]:.2f} deg'
    '6.03 deg'

    """
    if isinstance(vehicle, str):
        vehicle = load_vehicle(vehicle)
    params, file_options = ((vehicle.parameters, vehicle.options) if isinstance(vehicle, Vehicle)
                            else (vehicle, ModelOptions()))
    if isinstance(params, FullVehicleParameters):
        if controller is not None or actuators is not None:
            raise ValueError('a full vehicle runs open loop for now (controller and actuators '
                             "are the roll plane's)")
        options = _options(model, ModelOptions())
        grid, u = _full_vehicle_inputs(params, scenario_or_inputs, duration_s, step_s, seed,
                                       speed_m_per_s)
        built = build_model(params, options, step_s, hold, 0.0, method=method)
        runner = built.record_runner()
        x = runner.run(built.model.static_state(u[0]), u)
        return FullVehicleRun(grid, x, u, built, imu_mount_m=imu_mount_m,
                              events=runner.counts() if built.nonlinear else None)
    options = _options(model, file_options)
    grid, u = _inputs(scenario_or_inputs, duration_s, step_s, seed)
    if controller is None:
        if actuators is not None:
            raise ValueError("actuators: they act on a controller's commands (controller=...); "
                             'open loop, give their applied values as input columns 5..9')
        built = build_model(params, options, step_s, hold,
                            InputLimits().max_lateral_acceleration_m_per_s2, method=method)
        runner = built.record_runner()
        x = runner.run(built.model.static_state(u[0]), u)
        counts = getattr(runner, 'counts', None)
        return Run(grid, x, u, built, imu_mount_m=imu_mount_m,
                   events=counts() if counts else None)
    if hold != 'foh':
        raise ValueError(f'hold = {hold!r}: the closed loop steps with foh')
    if isinstance(actuators, dict):
        actuators = ActuatorSettings.from_parameters({'actuator.anti_roll_enabled': True,
                                                      **actuators})
    actuators = actuators or default_actuators()
    if controller == 'roll_lqr':
        controller = RollController(params, period_s, actuators.anti_roll_time_constant_s,
                                    actuators.anti_roll_moment_limit_n_m,
                                    imu_mount_m=imu_mount_m)
    elif not callable(getattr(controller, 'command', None)):
        raise ValueError(f'controller = {controller!r}: None, "roll_lqr", or an object with '
                         'command(measurements) -> anti-roll moment (N m)')
    loop = simulate_inputs(params, grid, u, controller, options, step_s, period_s, actuators,
                           imu_mount_m, method)
    built = build_model(params, options, step_s, hold,
                        InputLimits().max_lateral_acceleration_m_per_s2, actuators, method)
    x0 = built.model.static_state(u[0])
    return Run(grid, np.vstack([x0, loop.states]), np.vstack([u[:1], loop.inputs]), built,
               imu_mount_m=imu_mount_m)


def _full_vehicle_inputs(vehicle, given, duration_s, step_s, seed, speed_m_per_s):
    """Return (grid, u) of a full vehicle: rows as given, or a scenario under its front."""
    names = input_names(vehicle)
    if isinstance(given, (str, ScenarioSettings)):
        grid, u = _inputs(given, duration_s, step_s, seed)
        settings = given if isinstance(given, ScenarioSettings) else ScenarioSettings(
            scenario=given, duration_s=duration_s, seed=seed)
        if settings.pothole_wheels != 'track':
            # The seeds' patterns: the pothole under those wheels at once, none behind another.
            source = ExcitationSource(settings)
            count = source.count_until(grid[-1])
            samples, wheels, heights, rates = source.wheel_samples(0, count, vehicle.axle_names)
            value, _ = track_on_grid(grid, samples.time_s, np.hstack([
                heights, rates, samples.lateral_acceleration_m_per_s2[:, None]]))
            rows = np.zeros((len(grid), len(names)))
            rows[:, :2 * len(wheels)] = value[:, :2 * len(wheels)]
            rows[:, names.index(LATERAL_ACCELERATION_INPUT)] = value[:, -1]
            return grid, rows
        if speed_m_per_s is None:
            speed_m_per_s = (settings.pothole_speed_m_per_s if settings.scenario == 'pothole'
                             else settings.road_speed_m_per_s)
        return grid, wheel_inputs(vehicle, grid, u[:, 0], u[:, 1], speed_m_per_s, u[:, 4],
                                  left_rate_m_per_s=u[:, 2], right_rate_m_per_s=u[:, 3])
    u = np.asarray(given, float)
    if u.ndim != 2 or u.shape[1] != len(names):
        raise ValueError(f'inputs have shape {np.shape(given)}: expected (samples, '
                         f'{len(names)}), one row per step of {", ".join(names)}')
    if duration_s is not None:
        u = u[:int(round(duration_s / step_s)) + 1]
    return np.arange(len(u)) * step_s, u


def _options(model, file_options: ModelOptions) -> ModelOptions:
    if isinstance(model, ModelOptions):
        return model
    if model == 'linear':
        return ModelOptions(kind='linear', dof=file_options.dof,
                            overturning_moment=file_options.overturning_moment)
    if model == 'nonlinear':
        return ModelOptions(kind='nonlinear')
    raise ParameterError(f'model = {model!r}: expected one of {", ".join(MODEL_KINDS)} or a '
                         'ModelOptions')


def _inputs(scenario_or_inputs, duration_s, step_s, seed):
    """Return (grid, u (n, 10)) of a scenario or an input record."""
    given = scenario_or_inputs
    if isinstance(given, (str, ScenarioSettings)):
        if duration_s is None or not duration_s > 0:
            raise ValueError(f'duration_s = {duration_s!r}: a scenario needs a duration > 0 s')
        if isinstance(given, str):
            if given not in SCENARIOS:
                raise ValueError(f'scenario {given!r}: not one of {", ".join(SCENARIOS)}')
            given = ScenarioSettings(scenario=given, duration_s=duration_s, seed=seed)
        grid, u = ExcitationSource(given).model_inputs(duration_s, step_s)
        return grid, full_inputs(u)
    u = np.asarray(given, float)
    if u.ndim != 2 or u.shape[1] not in (N_EXCITATION_INPUTS, N_INPUTS):
        raise ValueError(f'inputs have shape {u.shape}: expected (samples, '
                         f'{N_EXCITATION_INPUTS}) or (samples, {N_INPUTS}), one row per step')
    if duration_s is not None:
        u = u[:int(round(duration_s / step_s)) + 1]
    return np.arange(len(u)) * step_s, full_inputs(u)
