"""
A simulation session without ROS: input acceptance, sample tracks, stepping to a clock, outputs.

sim_node feeds it the samples it takes and its clock readings; panhard-replay feeds it a
recording's samples in the order and at the clock readings the node recorded them with, and
ticks it at the clock readings the node ticked at. One acceptance path and one stepping path, so
the replay "as run" reproduces the live run to the bit: late samples, overruns and skipped steps
included.
"""

from collections import Counter
import dataclasses
from typing import NamedTuple, Optional

import numpy as np

from .acceptance import (
    ACCEPTED,
    check_batch,
    CheckedBatch,
    InputLimits,
    SampleBatch,
)
from .actuators import Actuation, ActuatorSettings, COMMAND_TOPICS, passive
from .clocked import ClockedSimulation
from .imu import BODY_KINEMATICS, ImuSettings, LONGITUDINAL_INPUT, SPRUNG_KINEMATICS
from .imu import StrapdownImu
from .wheel_tracks import WheelTracksSimulation
from ..analysis.metrics import LTR_WARNING_THRESHOLD, off_road, OUTPUTS
from ..analysis.rollover_preview import NonlinearRolloverPreview, RolloverPreview
from ..physics.drawing import body_point
from ..physics.full_vehicle import FullVehicleModel, LATERAL_ACCELERATION_INPUT
from ..physics.full_vehicle_nonlinear import compile_integrator as compile_full_vehicle_integrator
from ..physics.full_vehicle_nonlinear import NonlinearFullVehicleModel
from ..physics.full_vehicle_parameters import FullVehicleParameters, vehicle_from_flat
from ..physics.kinetostatics import KinetostaticModel, RollCentreTable
from ..physics.nonlinear import (
    compile_integrator,
    INTEGRATION_METHODS,
    method_code,
    NonlinearDiscretisation,
    NonlinearRollPlaneModel,
    NonlinearStepper,
    RecordRunner,
    small_motion_limit,
)
from ..physics.parameters import ModelOptions, ParameterError
from ..physics.parameters import ParameterSpec as P
from ..physics.roll_plane import ANTI_ROLL_MOMENT, LATERAL_ACCELERATION, load_transfer_ratio
from ..physics.roll_plane import ROD_EXTENSION, ROD_FORCE
from ..physics.roll_plane import RollPlaneModel
from ..physics.stepping import discrete_model, ModalFilter, Stepper

TOPICS = ('road_profile', 'lateral_acceleration')
# A full vehicle's: the longitudinal acceleration as well (braking and driving pitch).
FULL_VEHICLE_TOPICS = TOPICS + ('longitudinal_acceleration',)
# A full vehicle's speed, with its road under the front wheels (input.road_speed_m_per_s > 0).
ROAD_SPEED_TOPIC = 'road_speed'
# The body's pitch among a full vehicle's outputs (zero for one axle, which has no pitch).
PITCH_OUTPUTS = ('sprung_pitch_rad', 'sprung_vpitch_rate_rad_per_s', 'sprung_apitch_rad_per_s2')
# The actuators' applied values among the outputs (`outputs`), from the inputs now.
APPLIED_OUTPUTS = (('panhard_rod_force_n', ROD_FORCE), ('panhard_rod_extension_m', ROD_EXTENSION),
                   ('anti_roll_moment_n_m', ANTI_ROLL_MOMENT))
# The session's settings as the node declares them; the replay reads recorded ones by these.
INTEGRATION_PARAMETERS = (
    P('integration.step_s', 0.001, 'fixed integration step', 's', 1e-4, 0.02, read_only=True),
    P('integration.hold', 'foh', 'input hold between samples: foh (linear) or zoh',
      choices=('foh', 'zoh'), read_only=True),
    P('integration.method', 'dop853',
      "a nonlinear model's fixed-step method: dop853 (8th order) or rk4 (4th order, about 3x "
      'faster; its error in doc/nonlinear.md); the linear models step exactly',
      choices=INTEGRATION_METHODS, read_only=True),
    P('integration.max_substeps_per_tick', 200,
      'most steps per timer tick; beyond it the simulation jumps to the clock (counted)',
      low=1, high=100000),
)
LTR_WARNING_PARAMETER = P('rollover.ltr_warning_threshold', LTR_WARNING_THRESHOLD,
                          '|LTR| above which the rollover warning is raised', '', 0.0, 1.0)
SESSION_PARAMETERS = (*INTEGRATION_PARAMETERS, LTR_WARNING_PARAMETER)
# A full vehicle's: where its road comes from.
FULL_VEHICLE_SESSION_PARAMETERS = (
    P('input.road_speed_m_per_s', 0.0,
      "a full vehicle's road: 0, a road_profile sample names every wheel; above 0, it names "
      "the front axle's left and right, and each axle behind meets them its wheelbase over "
      'this speed later', 'm/s', 0.0, 100.0, read_only=True),
)
_SESSION_SPECS = {spec.name: spec for spec in SESSION_PARAMETERS + FULL_VEHICLE_SESSION_PARAMETERS}


def setting(values, name):
    """Return the session setting `name` from node parameters (name -> value), or its default."""
    spec = _SESSION_SPECS[name]
    return spec.kind(values.get(name, spec.default))


class BuiltModel(NamedTuple):
    """Everything a session steps with, built (and checked) before it is installed."""

    model: object          # RollPlaneModel, NonlinearRollPlaneModel or FullVehicleModel
    discrete: object       # physics.discretize.DiscreteModel or NonlinearDiscretisation
    table: Optional[RollCentreTable]   # the roll plane's roll centres (a full vehicle: None)

    @property
    def system(self):
        """Return the model's labelled outputs (a LinearSystem, or NonlinearOutputs)."""
        return self.model.system

    @property
    def names(self):
        """Return the output names."""
        return self.model.system.output_names

    @property
    def nonlinear(self) -> bool:
        """Return whether this is a nonlinear model (the roll plane's or a full vehicle's)."""
        return isinstance(self.model, (NonlinearRollPlaneModel, NonlinearFullVehicleModel))

    @property
    def full_vehicle(self) -> bool:
        """Return whether this is a full vehicle (several axles, pitch), linear or nonlinear."""
        return isinstance(self.model, (FullVehicleModel, NonlinearFullVehicleModel))

    @property
    def lateral_input(self) -> int:
        """Return the lateral acceleration's column in the model's inputs."""
        if self.full_vehicle:
            return self.model.input_names.index(LATERAL_ACCELERATION_INPUT)
        return LATERAL_ACCELERATION

    @property
    def small_motion_model(self):
        """
        Return the linear model that predicts this one's spectra (itself, if linear).

        The nonlinear roll plane's `small_motion_limit`, the nonlinear full vehicle's linear
        full vehicle.
        """
        if isinstance(self.model, NonlinearFullVehicleModel):
            return self.model.linear
        if self.nonlinear:
            return small_motion_limit(self.model.params)
        return self.model

    @property
    def topics(self) -> tuple:
        """Return the excitation's input topics: the road, the accelerations."""
        return FULL_VEHICLE_TOPICS if self.full_vehicle else TOPICS

    def clocked(self, stepper, now_s, max_substeps, actuation, road_speed_m_per_s=None):
        """
        Return the stepping to a clock of this model's stepper.

        A roll plane's `ClockedSimulation`; a full vehicle's `WheelTracksSimulation`, the road
        under every wheel, or with `road_speed_m_per_s` under the front wheels only.
        """
        if self.full_vehicle:
            return WheelTracksSimulation(stepper, now_s, self.model.vehicle, max_substeps,
                                         road_speed_m_per_s)
        return ClockedSimulation(stepper, now_s, max_substeps, actuation)

    @property
    def options(self) -> ModelOptions:
        """Return the ModelOptions built (for the nonlinear model: kind nonlinear, 5-DOF)."""
        return ModelOptions(kind='nonlinear') if self.nonlinear else self.model.options

    def stepper(self, x0, linear_class=Stepper, keep_states=False):
        """Return a stepper for this model from x0 (`linear_class` for a linear one)."""
        if self.nonlinear:
            return NonlinearStepper(self.discrete, x0, keep_states=keep_states)
        return linear_class(self.discrete, x0)

    def output_of_state(self, state) -> np.ndarray:
        """Return the outputs of a stepper's sampled state (`advance_sampled`)."""
        if self.nonlinear:
            return self.system.output_of(*state)   # the tyres' contact as the state has it
        return self.system.output_of(state)

    def metric_outputs(self, x, u) -> np.ndarray:
        """
        Return the one metric set's outputs (`analysis.metrics.OUTPUTS`) of rows of x and u.

        A full vehicle's `tyre_left` and `tyre_right` are the sums of its left and of its
        right tyres (the whole vehicle's LTR and lift-off figures), its body's motion the rest.
        """
        if not self.full_vehicle:
            return self.system.output(x, u, outputs=OUTPUTS)
        vehicle = self.model.vehicle
        sides = {side: vehicle.tyre_outputs(side) for side in ('left', 'right')}
        names = [name for name in OUTPUTS if name not in ('tyre_left', 'tyre_right')]
        y = self.system.output(x, u, outputs=names + [*sides['left'], *sides['right']])
        k, n = len(names), len(vehicle.axles)
        columns = dict(zip(names, y[:, :k].T))
        columns['tyre_left'] = y[:, k:k + n].sum(axis=1)
        columns['tyre_right'] = y[:, k + n:].sum(axis=1)
        return np.column_stack([columns[name] for name in OUTPUTS])

    def state_of_sample(self, sample) -> np.ndarray:
        """Return the state of a stepper's sample (`advance_sampled`): x without u."""
        return sample[0] if self.nonlinear else sample[:self.model.n_states]

    def input_of_sample(self, sample) -> np.ndarray:
        """Return the inputs of a stepper's sample (`advance_sampled`): u."""
        return sample[1] if self.nonlinear else sample[self.model.n_states:]

    def record_runner(self):
        """Return a whole-record runner (`run(x0, u)`): a ModalFilter, or a RecordRunner."""
        return RecordRunner(self.discrete) if self.nonlinear else ModalFilter(self.discrete)


def build_model(vehicle, options, step_s, hold, max_lateral_acceleration_m_per_s2,
                actuators: ActuatorSettings = None, method: str = 'dop853'):
    """
    Build a model (`options.kind`), its stepping and its roll-centre table; raise if any fails.

    `vehicle` is a roll plane's VehicleParameters, or a FullVehicleParameters (the linear or
    the nonlinear full vehicle, no roll-centre table, no actuators). A nonlinear model steps by
    `method` (`integration.method`).

    The linear model's step matrix, output map and static state must be finite, the nonlinear
    model's static state too, or the model is refused: a parameter change is validated by
    building all of it. `actuators` must suit the model (ActuatorSettings.check_model).
    """
    method_code(method)   # (a linear model's too: a misspelt method is refused everywhere)
    if isinstance(vehicle, FullVehicleParameters):
        if actuators is not None and actuators.enabled:
            raise ParameterError('actuator.*: a full vehicle has no actuators yet')
        if options.kind == 'nonlinear':
            model = NonlinearFullVehicleModel(vehicle)
            discrete = NonlinearDiscretisation(model, step_s, hold, method)
            compile_full_vehicle_integrator()
            _check_finite((('static state', model.static_state()),))
            return BuiltModel(model, discrete, None)
        model = FullVehicleModel(vehicle)
        discrete = model.system.discretize(step_s, hold)
        _check_finite((('discretised step matrix', discrete.step_matrix),
                       ('static state', model.static_state()), ('output map', model.system.cd)))
        return BuiltModel(model, discrete, None)
    if actuators is not None:
        actuators.check_model(options)
    max_force = vehicle.sprung_mass_kg * max_lateral_acceleration_m_per_s2
    table = RollCentreTable(KinetostaticModel(vehicle), max_force, nodes_per_side=40)
    if options.kind == 'nonlinear':
        model = NonlinearRollPlaneModel(vehicle)
        discrete = NonlinearDiscretisation(model, step_s, hold, method)
        compile_integrator()
        checks = (('static state', model.static_state()),)
    else:
        model = RollPlaneModel(vehicle, options)
        discrete = discrete_model(model, step_s, hold)
        checks = (('discretised step matrix', discrete.step_matrix),
                  ('static state', model.static_state()), ('output map', model.system.cd))
    _check_finite(checks)
    return BuiltModel(model, discrete, table)


def _check_finite(checks):
    for what, values in checks:
        if not np.all(np.isfinite(values)):
            raise ArithmeticError(f'the model for these parameters has a non-finite {what}')


def model_from_parameters(values, vehicle, options, step_s=None,
                          actuators: ActuatorSettings = None) -> BuiltModel:
    """
    Build the model a session steps for node parameters `values` (name -> value): `build_model`.

    The step, hold and method are `integration.*` (`step_s` given: that step instead), the
    roll-centre table's range `input.max_lateral_acceleration_m_per_s2`, the actuators
    `actuator.*` (`actuators` given: those).
    """
    limits = InputLimits.from_parameters(values)
    return build_model(vehicle, options,
                       setting(values, 'integration.step_s') if step_s is None else step_s,
                       setting(values, 'integration.hold'),
                       limits.max_lateral_acceleration_m_per_s2,
                       ActuatorSettings.from_parameters(values) if actuators is None
                       else actuators, setting(values, 'integration.method'))


def session_from_parameters(values, vehicle=None, options=None, *, step_s=None, time_s=0.0,
                            stepper_class=Stepper, keep_states=False) -> 'SimulationSession':
    """
    Return the session sim_node runs for its parameters `values` (name -> value).

    The vehicle and model from `vehicle.*` and `model.*` unless given (a full vehicle's, with
    `vehicle.axles`, `axle.*`, `bogie.*`, `payload.*` and `input.road_speed_m_per_s`); the input
    limits, the most steps per tick, the actuators and the IMU from theirs (the defaults where
    absent). The
    node and the replay both build theirs here. ParameterError or ArithmeticError if the model
    cannot be built.
    """
    if vehicle is None or options is None:
        from_values = vehicle_from_flat(values)
        vehicle = from_values[0] if vehicle is None else vehicle
        options = from_values[1] if options is None else options
    actuators = ActuatorSettings.from_parameters(values)
    speed = None
    if isinstance(vehicle, FullVehicleParameters):
        speed = setting(values, 'input.road_speed_m_per_s') or None
    session = SimulationSession(
        model_from_parameters(values, vehicle, options, step_s, actuators),
        InputLimits.from_parameters(values), setting(values, 'integration.max_substeps_per_tick'),
        time_s, stepper_class=stepper_class, keep_states=keep_states, actuators=actuators,
        road_speed_m_per_s=speed)
    imu = ImuSettings.from_parameters(values)
    if imu.rate_hz > 0.0:
        session.set_imu(StrapdownImu(imu))
    return session


class TickContacts:
    """
    The linear model's tyre events as `tyre_contact` reports them, counted at the ticks given.

    Each tyre is on the road where its force is not below zero; a lift-off or a landing is a
    change of that between two ticks, and the time off the road sums the ticks' spacing. The
    tyres are named by `wheels`: the roll plane's left and right, or a full vehicle's wheels.
    """

    def __init__(self, wheels=('left', 'right')):
        self.wheels = tuple(wheels)
        self.counts = {}
        for kind in ('lift_offs', 'landings'):
            self.counts.update({f'{kind}_{w}': 0 for w in self.wheels})
        self.counts.update({f'airborne_{w}_s': 0.0 for w in self.wheels})
        self.counts['switches_unresolved'] = 0
        self._on = (True,) * len(self.wheels)
        self._time_s = None

    def update(self, time_s: float, on_road):
        """Take the tyres' contacts (in `wheels` order) at a tick at time_s."""
        for side, name in enumerate(self.wheels):
            if self._time_s is not None and not self._on[side]:
                self.counts[f'airborne_{name}_s'] += time_s - self._time_s
            if bool(on_road[side]) != self._on[side]:
                self.counts[f'{"landings" if on_road[side] else "lift_offs"}_{name}'] += 1
        self._on = tuple(bool(on) for on in on_road)
        self._time_s = time_s


class SimulationSession:
    """
    One vehicle's simulation driven by samples and a clock: what sim_node runs, without ROS.

    `offer_batch` accepts or rejects samples (counted by reason; `check` and `apply` are its
    two halves); `tick(now_s)` starts the step grid at the first reading (static equilibrium
    for the inputs then) and steps to each later one; `outputs()` gives the labelled outputs
    with the load transfer ratio, the lift-off flag and the roll centre in the road frame.
    """

    def __init__(self, built: BuiltModel, limits: InputLimits, max_substeps: int = 200,
                 time_s: float = 0.0, stepper_class=Stepper, keep_states=False,
                 actuators: ActuatorSettings = None, road_speed_m_per_s=None):
        self.actuators = passive() if actuators is None else actuators
        self.limits = limits
        # A full vehicle's road under its front wheels only, at this speed (None: every wheel).
        self.road_speed_m_per_s = road_speed_m_per_s
        # The input topics: the excitation's (a full vehicle's road under its front wheels: its
        # speed too), then the enabled actuators' commands.
        speed = ((ROAD_SPEED_TOPIC,) if built.full_vehicle and road_speed_m_per_s is not None
                 else ())
        self.topics = built.topics + speed + tuple(COMMAND_TOPICS[name]
                                                   for name in self.actuators.enabled)
        self.command_topics = {COMMAND_TOPICS[name]: name for name in self.actuators.enabled}
        # The replay's: a linear model's stepper class, a nonlinear stepper keeping its states.
        self.stepper_class = stepper_class
        self.keep_states = keep_states
        self.accepted = Counter()
        self.late = Counter()
        self.rejected = {topic: Counter() for topic in self.topics}
        self.started = False
        self.paused = False
        self.reset_note = ''   # why the last reset could not use the static equilibrium
        self.start_time_s = None
        self.sim: Optional[ClockedSimulation] = None
        self._max_substeps = int(max_substeps)
        self.imu: Optional[StrapdownImu] = None
        self.imu_samples = []   # (stamp ns, angular rate, specific force) since last taken
        self._preview = self._preview_key = self._preview_built = None
        self._last_preview = None   # (time_s, Preview): the nonlinear look-ahead's latest
        self._tick_contacts = TickContacts(
            built.model.vehicle.wheel_names if built.full_vehicle else ('left', 'right'))
        self.install(built, keep_state=False, now_s=time_s)

    @property
    def limits(self) -> InputLimits:
        """Return what inputs may be (the commands' bounds: the session's actuators')."""
        return self._limits

    @limits.setter
    def limits(self, limits: InputLimits):
        self._limits = dataclasses.replace(limits, commands=self.actuators.command_limits())

    # --- the model ------------------------------------------------------------------------------
    @property
    def model(self) -> RollPlaneModel:
        """Return the model being stepped."""
        return self.built.model

    @property
    def gravity_m_per_s2(self) -> float:
        """Return the vehicle's gravitational acceleration, m/s^2."""
        return self.model.params.gravity_m_per_s2

    @property
    def road_wheels(self) -> tuple:
        """
        Return the wheels a road sample gives, in its order.

        The roll plane's left and right; a full vehicle's every wheel, or with
        `road_speed_m_per_s` the front axle's left and right (the others follow them).
        """
        if self.built.full_vehicle and self.road_speed_m_per_s is None:
            return self.model.vehicle.wheel_names
        return ('left', 'right')

    @property
    def max_substeps(self) -> int:
        """Return the most steps one tick takes (beyond, the simulation jumps: an overrun)."""
        return self._max_substeps

    @max_substeps.setter
    def max_substeps(self, value: int):
        self._max_substeps = int(value)
        if self.sim is not None:
            self.sim.max_substeps = self._max_substeps

    def install(self, built: BuiltModel, keep_state: bool, now_s: float = 0.0):
        """
        Step with `built` from now on; the state is kept where the state vector is the same.

        ParameterError if the model cannot take the session's actuators (nothing is changed).
        """
        self.actuators.check_model(built.options)
        was_nonlinear = self.sim is not None and self.built.nonlinear
        self.built = built
        names = built.names
        # Where the IMU's kinematics are among the outputs (a one-axle full vehicle does not
        # pitch: its pitch terms are zero, read from past the outputs' end).
        self._kinematics = [names.index(name) if name in names else len(names) for name in (
            BODY_KINEMATICS if built.full_vehicle else SPRUNG_KINEMATICS)]
        self._unpitched = len(names) in self._kinematics
        # A full vehicle's IMU reads its longitudinal acceleration too: where it is in u.
        self._longitudinal = (built.model.input_names.index(LONGITUDINAL_INPUT)
                              if built.full_vehicle else None)
        old = self.sim
        if (keep_state and old is not None and old.stepper.x.shape[0] == built.model.n_states
                and built.nonlinear == was_nonlinear):
            old.stepper.set_discrete(built.discrete)
            return
        stepper = built.stepper(built.model.static_state(), self.stepper_class,
                                self.keep_states)
        if built.nonlinear and was_nonlinear:
            stepper.counters[:] = old.stepper.counters   # the events run on
        if old is not None:
            actuation = old.actuation
        elif self.actuators.enabled:
            actuation = Actuation(self.actuators, built.discrete.dt_s)
        else:
            actuation = None
        sim = built.clocked(stepper, now_s, self._max_substeps, actuation,
                            self.road_speed_m_per_s)
        self.sim = sim
        self._sample_imu()
        if old is not None:
            sim.road, sim.lateral = old.road, old.lateral
            if built.full_vehicle:
                sim.longitudinal, sim.speed = old.longitudinal, old.speed
            sim.time_s = old.time_s
            self.reset()

    # --- the IMU ------------------------------------------------------------------------------
    def set_imu(self, imu: Optional[StrapdownImu]):
        """
        Read `imu` (None: none) every `imu.settings.period_steps` steps from now on.

        Raise ParameterError (naming imu.rate_hz) unless its period is a whole number of steps.
        """
        if imu is not None:
            imu.settings.period_steps(self.sim.dt_s)
        self.imu = imu
        self._sample_imu()

    def _sample_imu(self):
        imu = self.imu
        every = imu.settings.period_steps(self.sim.dt_s) if imu is not None else 0
        self.sim.sample_every = every
        self.sim.on_sample = self._read_imu if every else None

    def _read_imu(self, time_ns: int, state):
        y = self.built.output_of_state(state)
        kinematics = (np.append(y, 0.0) if self._unpitched else y)[self._kinematics]
        longitudinal = (None if self._longitudinal is None
                        else self.built.input_of_sample(state)[self._longitudinal])
        rate, force = self.imu.read(kinematics, self.gravity_m_per_s2, longitudinal)
        self.imu_samples.append((time_ns, rate, force))

    def read_imu_rows(self, times_ns, y):
        """
        Read the IMU at several samples of a roll plane, as `_read_imu` reads each one.

        `y` are rows of the outputs at the samples' states (`BuiltModel.output_of_state`).
        """
        rates, forces = self.imu.read_rows(y[:, self._kinematics], self.gravity_m_per_s2)
        self.imu_samples.extend(zip(times_ns, rates, forces))

    def take_imu_samples(self) -> list:
        """Return the IMU's (stamp ns, angular rate, specific force) since the last call."""
        samples, self.imu_samples = self.imu_samples, []
        return samples

    # --- inputs ---------------------------------------------------------------------------------
    def offer_batch(self, batch: SampleBatch, now_s) -> CheckedBatch:
        """
        Accept or reject each sample of a batch (in order) at the clock reading(s) `now_s`.

        The accepted ones join their track and are counted, the rejected ones are counted by
        reason; the result says which was which and why. No tick may come between a batch's
        samples (the node offers what it takes before each tick).
        """
        checked = self.check(batch, now_s)
        self.apply(checked)
        return checked

    def check(self, batch: SampleBatch, now_s) -> CheckedBatch:
        """Check a batch after the latest sample accepted on its topic; nothing is kept yet."""
        return check_batch(batch, now_s, self.last_sample_s(batch.topic), self.limits)

    def apply(self, checked: CheckedBatch, rows: slice = slice(None)):
        """
        Keep and count the samples `rows` (a slice) of a checked batch, now.

        A batch may be checked at once and applied in parts, in order, with ticks between them
        (the replay: the samples between two recorded ticks); nothing else may be offered on its
        topic meanwhile.
        """
        batch = checked.batch
        topic = batch.topic
        accepted = checked.reason[rows] == ACCEPTED
        if accepted.all():
            ok = rows   # a slice: views instead of copies
        else:
            for reason, count in checked.counts(rows).items():
                self.rejected[topic][reason] += count
            ok = np.flatnonzero(accepted) + (rows.start or 0)
        times = checked.time_s[ok]
        if not len(times):
            return
        self.accepted[topic] += len(times)
        self._track(topic).extend(times, batch.track_rows(ok))
        # Late: the sample changes an input the simulation has already used. A sample shapes
        # the inputs from the previous sample's stamp on (interpolated towards it), the first
        # one from its own stamp, a command (held) from its own stamp; a replay "as stamped"
        # departs from the live run from here.
        if self.started:
            previous = checked.latest_s[ok]
            if topic in self.command_topics:
                previous = times
            previous = np.where(previous > -np.inf, previous, times)
            late = int(np.count_nonzero(self.sim.time_s >= previous))
            if late:
                self.late[topic] += late

    def keep_latest_only(self):
        """
        Drop every input sample but each track's latest.

        A session that only checks samples and never steps (the replay as stamped, which keeps
        its own) needs no more: the order and age rules look at the latest alone.
        """
        for topic in self.topics:
            track = self._track(topic)
            if track.last_time is not None:
                track.forget_before(track.last_time)

    @property
    def streamed_topics(self) -> tuple:
        """
        Return the inputs expected as streams: past input.max_age_s without a sample, stale.

        The road and the accelerations. Not the held ones, whose last value stands by design
        until the next: road_speed (the vehicle's speed, optional, often sent once) and the
        actuators' commands (with their own time-out, actuator.command_timeout_s).
        """
        return tuple(topic for topic in self.topics
                     if topic != ROAD_SPEED_TOPIC and topic not in self.command_topics)

    def last_sample_s(self, topic: str):
        """Return the stamp of the latest accepted sample of `topic`, or None."""
        return self._track(topic).last_time

    def _track(self, topic: str):
        if topic in self.command_topics:
            return self.sim.actuation.commands[self.command_topics[topic]]
        if topic == 'longitudinal_acceleration':
            return self.sim.longitudinal
        if topic == ROAD_SPEED_TOPIC:
            return self.sim.speed
        return self.sim.road if topic == 'road_profile' else self.sim.lateral

    # --- stepping -------------------------------------------------------------------------------
    def tick(self, now_s: float):
        """
        Step to the clock reading `now_s`; the first reading starts the step grid there.

        The first tick puts the vehicle at its static equilibrium under the inputs then (any
        reading, 0 included: a clock that has not started yet is the caller's to skip).
        """
        sim = self.sim
        if not self.started:
            sim.time_s = now_s
            self.reset()
            self.started = True
            self.start_time_s = now_s
            if sim.on_sample is not None:   # the IMU reads the first state too
                sim.on_sample(sim.time_ns, sim.stepper.sample())
        if self.paused:
            sim.time_s = now_s - (now_s - sim.time_s) % sim.dt_s
            sim.forget_used()
        else:
            sim.advance_to(now_s)

    def reset(self):
        """Put the state back to the static equilibrium for the inputs at the current time."""
        sim = self.sim
        u = sim.inputs_at(sim.time_s)
        try:
            x0 = self.model.static_state(u)
        except ArithmeticError:
            # The nonlinear vehicle has no equilibrium under these inputs (a_y past its
            # tip-over): it starts from its rest on a flat road and the inputs take it from there.
            x0 = self.model.static_state()
            self.reset_note = ('no static equilibrium under the current inputs: reset to the '
                               'rest on a flat road instead')
        else:
            self.reset_note = ''
        sim.stepper.reset(x0, u)

    def preview(self, horizon_s: float, points: int, extrapolate: bool, period_s: float = 0.0):
        """
        Return the look-ahead from the state now (`analysis.rollover_preview.Preview`), or None.

        Once the session has started: a linear model's `RolloverPreview` (its maps made once per
        model, horizon and points), or a nonlinear model's `NonlinearRolloverPreview` (the model
        run ahead). Either is run again only once `period_s` has passed since its last run
        (0: every call); between, the last one is returned with its time to lift shortened by
        the time since.
        The inputs are held, or with `extrapolate` the lateral acceleration goes on at the slope
        of its last two samples (the road is held: a road's future is not its slope).
        """
        if not self.started:
            return None
        # Kept with the model it was made for: a model's id could be a later one's.
        key = (horizon_s, points)
        if self._preview_key != key or self._preview_built is not self.built:
            kind = NonlinearRolloverPreview if self.built.nonlinear else RolloverPreview
            self._preview = kind(self.built.model if self.built.nonlinear else self.built.system,
                                 horizon_s, points)
            self._preview_key, self._preview_built = key, self.built
            self._last_preview = None
        now = self.sim.time_s
        if self._last_preview is not None:
            then, last = self._last_preview
            if 0.0 <= now - then < period_s - 1e-9:
                return last._replace(time_to_lift_s=max(0.0, last.time_to_lift_s - (now - then)))
        stepper = self.sim.stepper
        u = stepper.u
        du = None
        if extrapolate:
            du = np.zeros(len(u))
            du[self.built.lateral_input] = self.sim.lateral.latest_slope()[0]
        preview = self._preview(stepper.x, u, du)
        self._last_preview = (now, preview)
        return preview

    @property
    def rolled_over(self) -> bool:
        """Return whether the vehicle has rolled over (nonlinear model; terminal until reset)."""
        return getattr(self.sim.stepper, 'rolled_over', False)

    def contact_counts(self) -> dict:
        """
        Return the tyre events, by name (NonlinearStepper.counts).

        The nonlinear model's, each located by its integrator; the linear model's, counted by
        `count_tick_contacts` at the ticks it is given (its tyres pull: a lift-off is its force
        at or below zero, `analysis.metrics.off_road`).
        """
        stepper = self.sim.stepper
        return stepper.counts() if self.built.nonlinear else self._tick_contacts.counts

    def count_tick_contacts(self, y: dict, time_s: float):
        """Count the linear model's tyre events at a tick from its outputs `y` (see outputs)."""
        if not self.built.nonlinear:
            contacts = self._tick_contacts
            names = ([f'{w}_in_contact' for w in contacts.wheels] if self.built.full_vehicle
                     else ['tyre_left_in_contact', 'tyre_right_in_contact'])
            contacts.update(time_s, [y[name] for name in names])

    # --- outputs --------------------------------------------------------------------------------
    def output_vector(self) -> np.ndarray:
        """Return y = [C D] [x, u] + e now, in the order of `built.names`."""
        return self.sim.stepper.output_vector(self.built.system)

    def outputs(self) -> dict:
        """
        Return the named outputs now, with derived ones.

        `load_transfer_ratio` (+1: all load on the right tyre), `tyre_lift_off` (a tyre off the
        road; the linear model's: a tyre force at or below zero), `rolled_over` (the nonlinear
        vehicle has rolled over: its state stays there until a reset), `roll_centre_y_m` /
        `roll_centre_z_m` (the suspension's roll centre in the road frame at the sprung mass's
        current lateral load) and `roll_centre_table_clipped` (the load beyond the table's
        range).
        """
        y = dict(zip(self.built.names, self.output_vector().tolist()))
        if self.built.full_vehicle:
            return self._full_vehicle_outputs(y)
        y['load_transfer_ratio'] = float(load_transfer_ratio(y['tyre_left'], y['tyre_right']))
        if not self.built.nonlinear:   # the linear model's contact: its force's sign
            y['tyre_left_in_contact'] = float(not off_road(y['tyre_left']))
            y['tyre_right_in_contact'] = float(not off_road(y['tyre_right']))
        y['tyre_lift_off'] = not (y['tyre_left_in_contact'] and y['tyre_right_in_contact'])
        y['rolled_over'] = self.rolled_over
        force = -self.model.params.sprung_mass_kg * y['sprung_ay_m_per_s2']
        rc_y, rc_z, clipped = self.built.table(force)
        rc = body_point(y, 'unsprung', (rc_y, rc_z))
        y['roll_centre_y_m'], y['roll_centre_z_m'] = float(rc[0]), float(rc[1])
        y['roll_centre_table_clipped'] = clipped
        u = self.sim.stepper.u
        for name, column in APPLIED_OUTPUTS:
            y[name] = float(u[column])
        return y

    def _full_vehicle_outputs(self, y: dict) -> dict:
        """
        Add a full vehicle's derived outputs: each axle's and the whole vehicle's LTR, contacts.

        `<axle>_load_transfer_ratio`, `load_transfer_ratio` (its right tyres' load against its
        left ones'), `<wheel>_in_contact` (the nonlinear model's contact; the linear tyre's
        force above zero), `tyre_lift_off` and `rolled_over` (the nonlinear model's; the linear
        model does not roll over); `<axle>_roll_centre_y_m` /
        `_z_m`, its geometric roll centre (`AxleParameters.roll_centre_offset_m`) moving with
        the axle, in the road frame (`roll_centre_table_clipped`: False, there is no table).
        """
        vehicle = self.model.vehicle
        for name in PITCH_OUTPUTS:   # (one axle: the body does not pitch)
            y.setdefault(name, 0.0)
        for axle, parameters in zip(vehicle.axle_names, vehicle.axles):
            rc = body_point(y, axle, parameters.roll_centre_offset_m)
            y[f'{axle}_roll_centre_y_m'], y[f'{axle}_roll_centre_z_m'] = rc
            left, right = y[f'{axle}_tyre_left'], y[f'{axle}_tyre_right']
            y[f'{axle}_load_transfer_ratio'] = float(load_transfer_ratio(left, right))
            if not self.built.nonlinear:
                y[f'{axle}_left_in_contact'] = float(not off_road(left))
                y[f'{axle}_right_in_contact'] = float(not off_road(right))
        left, right = (sum(y[name] for name in vehicle.tyre_outputs(side))
                       for side in ('left', 'right'))
        y['load_transfer_ratio'] = float(load_transfer_ratio(left, right))
        y['tyre_lift_off'] = not all(y[f'{w}_in_contact'] for w in vehicle.wheel_names)
        y['rolled_over'] = self.rolled_over
        y['roll_centre_table_clipped'] = False
        return y
