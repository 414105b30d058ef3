"""
A simulation session without ROS: input acceptance, sample tracks, stepping to a clock, outputs.

sim_node feeds it the samples it takes and its clock readings; panhard-replay feeds it a
recording's samples in the order and at the clock readings the node recorded them with, and
ticks it at the clock readings the node ticked at. One acceptance path and one stepping path, so
the replay "as run" reproduces the live run to the bit: late samples, overruns and skipped steps
included.
"""

from collections import Counter
import math
from typing import NamedTuple, Optional

import numpy as np

from .inputs import (
    ACCEPTED,
    batch_from_messages,
    check_batch,
    CheckedBatch,
    InputLimits,
    SampleBatch,
)
from .kinetostatics import KinetostaticModel, RollCentreTable
from .parameters import ParameterSpec as P
from .realtime import ClockedSimulation
from .roll_plane import load_transfer_ratio, RollPlaneModel
from .simulate import discrete_model, Stepper

TOPICS = ('road_profile', 'lateral_acceleration')
# The session's settings as the node declares them; the replay reads recorded ones by these.
SESSION_PARAMETERS = (
    P('integration.step_s', 0.001, 'fixed integration step', 's', 1e-4, 0.02, read_only=True),
    P('integration.hold', 'foh', 'input hold between samples: foh (linear) or zoh',
      choices=('foh', 'zoh'), read_only=True),
    P('integration.max_substeps_per_tick', 200,
      'most steps per timer tick; beyond it the simulation jumps to the clock (counted)',
      low=1, high=100000),
    P('rollover.ltr_warning_threshold', 0.8, '|LTR| above which the rollover warning is raised',
      '', 0.0, 1.0),
)
_SESSION_SPECS = {spec.name: spec for spec in SESSION_PARAMETERS}


def setting(values, name):
    """Return the session setting `name` from node parameters (name -> value), or its default."""
    spec = _SESSION_SPECS[name]
    return spec.kind(values.get(name, spec.default))


# A recording's `log_times` (in its panhard_ros/parameters record) when each input is logged at
# the clock reading the session accepted it at and each tick's outputs at the tick's reading:
# what a replay "as run" needs.
LOG_TIMES = 'session clock'


class BuiltModel(NamedTuple):
    """Everything a session steps with, built (and checked) before it is installed."""

    model: RollPlaneModel
    discrete: object       # model.discretize.DiscreteModel
    table: RollCentreTable

    @property
    def system(self):
        """Return the model's LinearSystem (outputs, names)."""
        return self.model.system

    @property
    def names(self):
        """Return the output names."""
        return self.model.system.output_names


def build_model(vehicle, options, step_s, hold, max_lateral_acceleration_m_per_s2):
    """
    Build a model, its discretisation and its roll-centre table; raise if any part fails.

    Its step matrix, output map and static state must be finite, or the model is refused: a
    parameter change is validated by building all of it.
    """
    model = RollPlaneModel(vehicle, options)
    discrete = discrete_model(model, step_s, hold)
    max_force = vehicle.sprung_mass_kg * max_lateral_acceleration_m_per_s2
    table = RollCentreTable(KinetostaticModel(vehicle), max_force, nodes_per_side=40)
    checks = (('discretised step matrix', discrete.step_matrix),
              ('static state', model.static_state()), ('output map', model.system.cd))
    for what, values in checks:
        if not np.all(np.isfinite(values)):
            raise ArithmeticError(f'the model for these parameters has a non-finite {what}')
    return BuiltModel(model, discrete, table)


class SimulationSession:
    """
    One vehicle's simulation driven by samples and a clock: what sim_node runs, without ROS.

    `offer_batch` accepts or rejects samples (counted by reason; `check` and `apply` are its
    two halves); `tick(now_s)` starts the step grid at the first reading (static equilibrium
    for the inputs then) and steps to each later one; `outputs()` gives the labelled outputs
    with the load transfer ratio, the lift-off flag and the roll centre in the road frame.
    """

    def __init__(self, built: BuiltModel, limits: InputLimits, max_substeps: int = 200,
                 time_s: float = 0.0, stepper_class=Stepper):
        self.limits = limits
        self.stepper_class = stepper_class
        self.accepted = Counter()
        self.late = Counter()
        self.rejected = {topic: Counter() for topic in TOPICS}
        self.started = False
        self.paused = False
        self.start_time_s = None
        self.sim: Optional[ClockedSimulation] = None
        self._max_substeps = int(max_substeps)
        self.install(built, keep_state=False, now_s=time_s)

    # --- the model ------------------------------------------------------------------------------
    @property
    def model(self) -> RollPlaneModel:
        """Return the model being stepped."""
        return self.built.model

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
        """Step with `built` from now on; the state is kept where the state vector is the same."""
        self.built = built
        old = self.sim
        if keep_state and old is not None and old.stepper.x.shape[0] == built.model.n_states:
            old.stepper.set_discrete(built.discrete)
            return
        stepper = self.stepper_class(built.discrete, built.model.static_state())
        sim = ClockedSimulation(stepper, now_s, self._max_substeps)
        self.sim = sim
        if old is not None:
            sim.road, sim.lateral = old.road, old.lateral
            sim.time_s = old.time_s
            self.reset()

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
        # one from its own stamp; a replay "as stamped" departs from the live run from here.
        if self.started:
            previous = checked.latest_s[ok]
            previous = np.where(previous > -np.inf, previous, times)
            late = int(np.count_nonzero(self.sim.time_s >= previous))
            if late:
                self.late[topic] += late

    def offer(self, topic: str, msg, type_name: Optional[str], now_s: float):
        """Offer one message of `topic` (lateral: of `type_name`); its InputRejected, or None."""
        return self.offer_batch(batch_from_messages(topic, [msg], type_name), now_s).rejection(0)

    def last_sample_s(self, topic: str):
        """Return the stamp of the latest accepted sample of `topic`, or None."""
        return self._track(topic).last_time

    def _track(self, topic: str):
        return self.sim.road if topic == 'road_profile' else self.sim.lateral

    # --- stepping -------------------------------------------------------------------------------
    def tick(self, now_s: float) -> bool:
        """Step to the clock reading `now_s`; False until the clock has started (> 0)."""
        sim = self.sim
        if not self.started:
            if now_s <= 0.0:
                return False
            sim.time_s = now_s
            self.reset()
            self.started = True
            self.start_time_s = now_s
        if self.paused:
            sim.time_s = now_s - (now_s - sim.time_s) % sim.dt_s
        else:
            sim.advance_to(now_s)
        return True

    def reset(self):
        """Put the state back to the static equilibrium for the inputs at the current time."""
        sim = self.sim
        u = sim.inputs_at(sim.time_s)
        sim.stepper.reset(self.model.static_state(u), u)

    # --- outputs --------------------------------------------------------------------------------
    def output_vector(self) -> np.ndarray:
        """Return y = [C D] [x, u] + e now, in the order of `built.names`."""
        return self.built.system.output_of(self.sim.stepper.state_and_input)

    def outputs(self) -> dict:
        """
        Return the named outputs now, with three derived ones.

        `load_transfer_ratio` (+1: all load on the right tyre), `tyre_lift_off` (a tyre force
        below zero: the linear model's lift-off), `roll_centre_y_m` / `roll_centre_z_m` (the
        suspension's roll centre in the road frame at the sprung mass's current lateral load)
        and `roll_centre_table_clipped` (the load beyond the table's range).
        """
        y = dict(zip(self.built.names, self.output_vector().tolist()))
        y['load_transfer_ratio'] = float(load_transfer_ratio(y['tyre_left'], y['tyre_right']))
        y['tyre_lift_off'] = y['tyre_left'] < 0.0 or y['tyre_right'] < 0.0
        force = -self.model.params.sprung_mass_kg * y['sprung_ay_m_per_s2']
        rc_y, rc_z, clipped = self.built.table(force)
        roll = y['unsprung_roll_rad']
        c, s = math.cos(roll), math.sin(roll)
        y['roll_centre_y_m'] = y['unsprung_y_m'] + c * rc_y - s * rc_z
        y['roll_centre_z_m'] = y['unsprung_z_m'] + s * rc_y + c * rc_z
        y['roll_centre_table_clipped'] = clipped
        return y
