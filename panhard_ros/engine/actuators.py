"""
The active Panhard rod and the anti-roll actuator: commands in, applied values out, step by step.

Two actuators, each off unless a parameter turns it on:

- The active Panhard rod (`actuator.panhard_rod_mode`): `force`, a force along the rod between
  S and E (+ in tension, pulling S towards E), beside the passive rod; it does work only where
  the rod is not rigid (model.dof 9, through its bushings), so the other models refuse it.
  `length`, a commanded extension of the rod (+ longer, m): the rigid rod's constraint becomes
  |S - E| = L + extension, the 9-DOF rod's ends move apart along it.
- The anti-roll actuator (`actuator.anti_roll_enabled`): a moment between body and axle (+ about
  x on the body, N m; its reaction on the axle), as an active anti-roll bar gives.

Each takes the command in effect at the start of a step (the latest accepted command stamped at
or before it, held: a controller's output is piecewise constant), follows it through a
first-order lag of `*_time_constant_s`, its rate bounded by `*_rate_limit_*`; commands beyond
`*_limit_*` are refused where they are accepted (engine.acceptance), so the applied value stays
within the limit. The applied value at each step's end is a model input (linear between steps,
as the road is); the extension's rate and acceleration are its backward differences, so their
integrals telescope to the extension itself (a jump in the rate, as a command step gives, is
spread over one step).

Safe value: with no command in effect for longer than `actuator.command_timeout_s` (the
controller has stopped, or its commands are refused), an actuator's target is zero, the passive
vehicle, and the time-out is counted; the next accepted command takes over again. Before any
command the target is zero too, not counted.
"""

import math
from typing import NamedTuple

from .clocked import SampleTrack
from ..physics.parameters import checked_values, ParameterError
from ..physics.parameters import ParameterSpec as P

ROD_MODES = ('off', 'force', 'length')
ACTUATORS = ('panhard_rod', 'anti_roll')
COMMAND_TOPICS = {'panhard_rod': 'panhard_rod_command', 'anti_roll': 'anti_roll_command'}

ACTUATOR_PARAMETERS = (
    P('actuator.panhard_rod_mode', 'off',
      'the active Panhard rod: off (the passive rod), force (a force along the rod; model.dof 9, '
      'where the rod is not rigid) or length (a commanded extension of the rod)',
      choices=ROD_MODES, read_only=True),
    P('actuator.panhard_rod_force_limit_n', 40000.0,
      'largest |force| the active rod applies (force mode); a command beyond it is refused',
      'N', 0.0, 1e7, low_open=True, read_only=True),
    P('actuator.panhard_rod_force_rate_limit_n_per_s', 1e6,
      "largest rate of the active rod's force", 'N/s', 0.0, 1e10, low_open=True, read_only=True),
    P('actuator.panhard_rod_length_limit_m', 0.05,
      'largest |extension| of the active rod (length mode); a command beyond it is refused',
      'm', 0.0, 1.0, low_open=True, read_only=True),
    P('actuator.panhard_rod_length_rate_limit_m_per_s', 0.5,
      "largest rate of the active rod's extension", 'm/s', 0.0, 100.0, low_open=True,
      read_only=True),
    P('actuator.panhard_rod_time_constant_s', 0.02,
      "the active rod's first-order lag (0: none)", 's', 0.0, 10.0, read_only=True),
    P('actuator.anti_roll_enabled', False,
      'an active anti-roll moment between body and axle', read_only=True),
    P('actuator.anti_roll_moment_limit_n_m', 60000.0,
      'largest |moment| the anti-roll actuator applies; a command beyond it is refused', 'N m',
      0.0, 1e8, low_open=True, read_only=True),
    P('actuator.anti_roll_moment_rate_limit_n_m_per_s', 1e6,
      'largest rate of the anti-roll moment', 'N m/s', 0.0, 1e11, low_open=True,
      read_only=True),
    P('actuator.anti_roll_time_constant_s', 0.02,
      "the anti-roll actuator's first-order lag (0: none)", 's', 0.0, 10.0, read_only=True),
    P('actuator.command_timeout_s', 0.1,
      'an actuator with no command in effect for longer than this goes to zero (passive), '
      'counted', 's', 0.0, 3600.0, low_open=True, read_only=True),
)
_SPECS = {spec.name: spec for spec in ACTUATOR_PARAMETERS}
# The parameter that bounds each actuator's command, by the rod's mode.
COMMAND_LIMITS = {('panhard_rod', 'force'): 'actuator.panhard_rod_force_limit_n',
                  ('panhard_rod', 'length'): 'actuator.panhard_rod_length_limit_m',
                  ('anti_roll', 'moment'): 'actuator.anti_roll_moment_limit_n_m'}


class ActuatorSettings(NamedTuple):
    """The actuators' parameters (ACTUATOR_PARAMETERS without the `actuator.` prefix)."""

    panhard_rod_mode: str
    panhard_rod_force_limit_n: float
    panhard_rod_force_rate_limit_n_per_s: float
    panhard_rod_length_limit_m: float
    panhard_rod_length_rate_limit_m_per_s: float
    panhard_rod_time_constant_s: float
    anti_roll_enabled: bool
    anti_roll_moment_limit_n_m: float
    anti_roll_moment_rate_limit_n_m_per_s: float
    anti_roll_time_constant_s: float
    command_timeout_s: float

    @classmethod
    def from_parameters(cls, values) -> 'ActuatorSettings':
        """Take the settings from node parameters (name -> value), defaults where absent; check."""
        return cls(**checked_values(ACTUATOR_PARAMETERS, values))

    @property
    def enabled(self) -> tuple:
        """Return the actuators that are on, of ACTUATORS."""
        return tuple(name for name, on in zip(ACTUATORS, (self.panhard_rod_mode != 'off',
                                                          self.anti_roll_enabled)) if on)

    def command_kind(self, actuator: str) -> str:
        """Return what a command of `actuator` gives: 'force', 'length' or 'moment'."""
        return self.panhard_rod_mode if actuator == 'panhard_rod' else 'moment'

    def command_limit_parameter(self, actuator: str) -> str:
        """Return the parameter bounding `actuator`'s command."""
        return COMMAND_LIMITS[(actuator, self.command_kind(actuator))]

    def command_limit(self, actuator: str) -> float:
        """Return the bound on |command| of `actuator`, in its unit."""
        return getattr(self, self.command_limit_parameter(actuator).split('.', 1)[1])

    def command_limits(self) -> tuple:
        """Return (parameter, bound) of every command limit (InputLimits.commands)."""
        return tuple((name, getattr(self, name.split('.', 1)[1]))
                     for name in COMMAND_LIMITS.values())

    def check_model(self, options) -> None:
        """Raise ParameterError unless the model (ModelOptions) can take these actuators."""
        if self.panhard_rod_mode == 'force' and not (options.kind == 'linear'
                                                     and options.dof == 9):
            raise ParameterError(
                "actuator.panhard_rod_mode = 'force' needs model.kind linear with model.dof 9: "
                f'with model.kind {options.kind}, model.dof {options.dof} the rod is rigid and '
                'carries a force along it without doing work; use length, or the 9-DOF model')

    def lags(self, step_s: float) -> dict:
        """Return a first-order lag per enabled actuator for the step `step_s`."""
        rod_force = self.panhard_rod_mode == 'force'
        made = {}
        if self.panhard_rod_mode != 'off':
            made['panhard_rod'] = Lag(
                self.command_limit('panhard_rod'),
                (self.panhard_rod_force_rate_limit_n_per_s if rod_force
                 else self.panhard_rod_length_rate_limit_m_per_s),
                self.panhard_rod_time_constant_s, step_s)
        if self.anti_roll_enabled:
            made['anti_roll'] = Lag(self.anti_roll_moment_limit_n_m,
                                    self.anti_roll_moment_rate_limit_n_m_per_s,
                                    self.anti_roll_time_constant_s, step_s)
        return made


def passive() -> ActuatorSettings:
    """Return the settings of a vehicle without actuators (every parameter at its default)."""
    return ActuatorSettings.from_parameters({})


class Lag:
    """A first-order lag with a bounded output rate, stepped exactly for a target held a step."""

    def __init__(self, limit: float, rate_limit: float, time_constant_s: float, step_s: float):
        self.limit = float(limit)
        self.max_change = float(rate_limit) * step_s
        self.follow = 1.0 - math.exp(-step_s / time_constant_s) if time_constant_s > 0 else 1.0
        self.value = 0.0

    def step(self, target: float) -> float:
        """Advance one step towards `target` (clipped to the limit); return the new value."""
        target = min(max(target, -self.limit), self.limit)
        change = (target - self.value) * self.follow
        change = min(max(change, -self.max_change), self.max_change)
        self.value += change
        return self.value


class Actuation:
    """
    The enabled actuators of one simulation: command tracks, lags and the applied inputs.

    `step(start_s)` takes one integration step from `start_s` and returns the actuators' model
    inputs at its end (physics.roll_plane's ROD_FORCE .. ANTI_ROLL_MOMENT); `applied` is the
    latest such row. `timeouts` counts, per actuator, each time it went to its safe value.
    """

    def __init__(self, settings: ActuatorSettings, step_s: float):
        self.settings = settings
        self.step_s = float(step_s)
        self.lags = settings.lags(step_s)
        self.commands = {name: SampleTrack(1) for name in ACTUATORS}
        self.timeouts = dict.fromkeys(ACTUATORS, 0)
        self._timed_out = dict.fromkeys(ACTUATORS, False)
        self._force_mode = settings.panhard_rod_mode == 'force'
        self._rate = 0.0   # the extension's rate over the last step
        self.applied = (0.0,) * 5

    def target(self, name: str, time_s: float) -> float:
        """Return the command `name` follows at `time_s`: the one in effect, or zero (safe)."""
        held = self.commands[name].held(time_s)
        if held is None:
            return 0.0
        stamp, value = held
        if time_s - stamp > self.settings.command_timeout_s:
            if not self._timed_out[name]:
                self._timed_out[name] = True
                self.timeouts[name] += 1
            return 0.0
        self._timed_out[name] = False
        return value[0]

    def timed_out(self, name: str) -> bool:
        """Return whether `name` holds its safe value for want of a command in effect."""
        return self._timed_out[name]

    def step(self, start_s: float) -> tuple:
        """Advance the actuators one step from `start_s`; return their inputs at its end."""
        force = extension = rate = acceleration = moment = 0.0
        rod = self.lags.get('panhard_rod')
        if rod is not None:
            before = rod.value
            value = rod.step(self.target('panhard_rod', start_s))
            if self._force_mode:
                force = value
            else:
                extension = value
                rate = (value - before) / self.step_s
                acceleration = (rate - self._rate) / self.step_s
                self._rate = rate
        anti_roll = self.lags.get('anti_roll')
        if anti_roll is not None:
            moment = anti_roll.step(self.target('anti_roll', start_s))
        self.applied = (force, extension, rate, acceleration, moment)
        return self.applied
