"""
One simulated run as a labelled result: times, states, inputs and every output by name.

In the spirit of python-control's `TimeResponseData`: `simulate` and `replay` return one `Run`,
whatever the model; `run['sprung_roll_rad']` is a column, `to_pandas()` a table, `figures()` the
run's figures (`analysis.metrics`, the set the replay's summary has), `plot()` a figure on
matplotlib's object API. The outputs are evaluated from the states and inputs when asked for (a
long run keeps its states, not every output of every step).
"""

import numpy as np

from .analysis.metrics import lift_offs, LTR_WARNING_THRESHOLD, off_road, OUTPUTS, RunMetrics
from .engine.imu import roll_plane_reading, SPRUNG_KINEMATICS, strapdown_reading
from .physics.drawing import body_point, spring_compressions
from .physics.roll_plane import ANTI_ROLL_MOMENT, INPUT_NAMES, load_transfer_ratio
from .physics.roll_plane import ROD_EXTENSION, ROD_FORCE

# The outputs a Run derives from the model's, as sim_node publishes them (units in the names).
DERIVED_OUTPUTS = (
    'load_transfer_ratio', 'tyre_left_in_contact', 'tyre_right_in_contact', 'tyre_lift_off',
    'roll_centre_y_m', 'roll_centre_z_m', 'roll_centre_table_clipped',
    'panhard_rod_force_n', 'panhard_rod_extension_m', 'anti_roll_moment_n_m',
    'suspension_left_m', 'suspension_right_m',
    'imu_angular_velocity_x_rad_per_s', 'imu_specific_force_y_m_per_s2',
    'imu_specific_force_z_m_per_s2',
)
_APPLIED = {'panhard_rod_force_n': ROD_FORCE, 'panhard_rod_extension_m': ROD_EXTENSION,
            'anti_roll_moment_n_m': ANTI_ROLL_MOMENT}
_IMU = ('imu_angular_velocity_x_rad_per_s', 'imu_specific_force_y_m_per_s2',
        'imu_specific_force_z_m_per_s2')


class Run:
    """
    A run of one model: its step times, states, inputs and outputs, each by name.

    Parameters
    ----------
    time_s : array_like, shape (n,)
        Step times, s, from the run's time origin (`origin_s` on the clock the inputs were
        stamped on).
    states : array_like, shape (n, n_states)
        The model's state at each step (`state_names`; the nonlinear model's with its tyres'
        modes, as its stepper keeps them).
    inputs : array_like, shape (n, 10)
        The model's inputs at each step (`input_names`: the road under each tyre and its rate,
        the lateral acceleration, the actuators' applied values), SI.
    model : BuiltModel
        The model that ran (`engine.session.build_model`): its labelled outputs, its vehicle.
    origin_s : float, optional
        The clock reading of time 0 (a replay: the first input sample's stamp).
    imu_mount_m : sequence of 3 floats, optional
        Where the IMU outputs are read, from the sprung cg in body axes, m (ideal: no noise).
    events : dict, optional
        The tyres' lift-offs, landings and time off the road (the nonlinear model's, by name).

    Examples
    --------
    >>> import panhard_ros
    >>> bus = panhard_ros.load_vehicle('highway_bus')
    >>> run = panhard_ros.simulate(bus, 'lane_change', duration_s=2.0)
    >>> run['sprung_roll_rad'].shape
    (2001,)

    """

    def __init__(self, time_s, states, inputs, model, *, origin_s: float = 0.0,
                 imu_mount_m=(0.0, 0.0, 0.0), events=None):
        self.time_s = np.asarray(time_s, float)
        self.states = np.asarray(states, float)
        self.inputs = np.asarray(inputs, float)
        n = len(self.time_s)
        if self.states.shape[0] != n or self.inputs.shape[0] != n:
            raise ValueError(f'time_s has {n} rows, states {self.states.shape[0]}, inputs '
                             f'{self.inputs.shape[0]}: one row per step each')
        self.model = model
        self.origin_s = float(origin_s)
        self.imu_mount_m = tuple(float(v) for v in imu_mount_m)
        self.events = dict(events) if events else {}
        self._cache = {}

    # --- names ----------------------------------------------------------------------------
    @property
    def kind(self) -> str:
        """Return the model's kind: 'linear' or 'nonlinear'."""
        return self.model.options.kind

    @property
    def state_names(self) -> tuple:
        """Return the states' names, in the order of `states`' columns."""
        return tuple(self.model.system.state_names)

    @property
    def input_names(self) -> tuple:
        """Return the inputs' names, in the order of `inputs`' columns (every model's)."""
        return INPUT_NAMES

    @property
    def output_names(self) -> tuple:
        """Return every output's name: the model's, then DERIVED_OUTPUTS."""
        own = tuple(self.model.names)
        return own + tuple(name for name in DERIVED_OUTPUTS if name not in own)

    @property
    def step_s(self) -> float:
        """Return the step between rows, s."""
        return float(self.model.discrete.dt_s)

    def __len__(self) -> int:
        """Return the number of steps."""
        return len(self.time_s)

    def __repr__(self) -> str:
        """Say what run this is."""
        span = f'{self.time_s[0]:g}..{self.time_s[-1]:g} s' if len(self) else 'empty'
        return (f'<Run {self.kind} {self.model.options.dof}-DOF, {len(self)} steps, {span}, '
                f'{len(self.output_names)} outputs>')

    # --- values -----------------------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        """Return one output, state or input over the run (n,), by name."""
        if name in self._cache:
            return self._cache[name]
        if name in self.model.names:
            self._cache.update(self._model_outputs([name]))
        elif name in DERIVED_OUTPUTS:
            self._cache.update(self._derived(name))
        elif name in self.state_names:
            return self.states[:, self.state_names.index(name)]
        elif name in self.input_names:
            return self.inputs[:, self.input_names.index(name)]
        else:
            raise KeyError(f'{name!r}: not an output, state or input of this run (outputs: '
                           f'{", ".join(self.output_names)})')
        return self._cache[name]

    def outputs(self, names=None) -> np.ndarray:
        """Return the outputs as an array (n, k): all of them, or those named, in that order."""
        names = self.output_names if names is None else tuple(names)
        missing = [n for n in names if n in self.model.names and n not in self._cache]
        if missing:
            self._cache.update(self._model_outputs(missing))
        return np.column_stack([self[name] for name in names]) if names else np.empty((len(self),
                                                                                       0))

    def _model_outputs(self, names):
        y = self.model.system.output(self.states, self.inputs, outputs=list(names))
        return {name: y[:, i] for i, name in enumerate(names)}

    def _derived(self, name):
        if name in _APPLIED:
            return {name: self.inputs[:, _APPLIED[name]]}
        if name == 'load_transfer_ratio':
            return {name: load_transfer_ratio(self['tyre_left'], self['tyre_right'])}
        if name in ('tyre_left_in_contact', 'tyre_right_in_contact'):   # the linear model's
            side = name.split('_')[1]
            return {name: (~off_road(self[f'tyre_{side}'])).astype(float)}
        if name == 'tyre_lift_off':
            return {name: ((self['tyre_left_in_contact'] == 0)
                           | (self['tyre_right_in_contact'] == 0)).astype(float)}
        if name.startswith('roll_centre_'):
            force = -self.model.model.params.sprung_mass_kg * self['sprung_ay_m_per_s2']
            table = self.model.table
            rc = table.centres(force)
            y = {key: self[key] for key in ('unsprung_y_m', 'unsprung_z_m', 'unsprung_roll_rad')}
            rc_y, rc_z = body_point(y, 'unsprung', (rc[:, 0], rc[:, 1]))
            clipped = ((force < table.min_force_n) | (force > table.max_force_n)).astype(float)
            return {'roll_centre_y_m': rc_y, 'roll_centre_z_m': rc_z,
                    'roll_centre_table_clipped': clipped}
        if name.startswith('suspension_'):
            y = {key: self[key] for key in ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad',
                                            'unsprung_y_m', 'unsprung_z_m', 'unsprung_roll_rad')}
            left, right = spring_compressions(self.model.model, y)
            return {'suspension_left_m': left, 'suspension_right_m': right}
        kinematics = [self[key] for key in SPRUNG_KINEMATICS]
        rate, force_y, force_z = roll_plane_reading(*strapdown_reading(
            kinematics, np.asarray(self.imu_mount_m), self.model.model.params.gravity_m_per_s2))
        return dict(zip(_IMU, (rate, force_y, force_z)))

    # --- views ------------------------------------------------------------------------------
    def to_pandas(self, names=None):
        """
        Return a pandas DataFrame: one row per step, indexed by `time_s`.

        Parameters
        ----------
        names : sequence of str, optional
            The columns: outputs, states or inputs by name (default: every output, then the
            inputs).

        Returns
        -------
        pandas.DataFrame
            Shape (n, len(names)); SI units, as the names say.

        """
        import pandas as pd
        names = self.output_names + self.input_names if names is None else tuple(names)
        frame = pd.DataFrame({name: self[name] for name in names},
                             index=pd.Index(self.time_s, name='time_s'))
        return frame

    def figures(self, ltr_threshold: float = LTR_WARNING_THRESHOLD) -> dict:
        """
        Return what the run comes to: `analysis.metrics.RunMetrics.figures`, units in the names.

        Parameters
        ----------
        ltr_threshold : float, optional
            |LTR| above which time is counted.

        Returns
        -------
        dict
            Peak and rms roll, ride (ISO 2631-1), peak |LTR| and time above the threshold,
            lift-offs and time off the road, smallest tyre force, the roll centre's range.

        """
        metrics = RunMetrics(self.step_s, ltr_threshold, self.model.table.centres,
                             self.model.model.params.sprung_mass_kg)
        metrics.add(self.outputs(OUTPUTS))
        return metrics.figures()

    def plot(self, names=('sprung_roll_rad', 'sprung_ay_m_per_s2', 'load_transfer_ratio'),
             fig=None):
        """
        Plot outputs against time, one axes each, on matplotlib's object API.

        Parameters
        ----------
        names : sequence of str, optional
            The outputs (or states, inputs) to plot; an angle in rad is shown in degrees.
        fig : matplotlib.figure.Figure, optional
            The figure to draw on (default: a new `Figure`, not registered with pyplot: no
            backend is chosen or switched).

        Returns
        -------
        matplotlib.figure.Figure

        """
        from matplotlib.figure import Figure
        fig = Figure(figsize=(9, 2.4 * len(names))) if fig is None else fig
        axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
        for ax, name in zip(axes, names):
            values, label = self[name], name
            if name.endswith('_rad'):
                values, label = np.degrees(values), name[:-len('_rad')] + '_deg'
            ax.plot(self.time_s, values)
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel('time (s)')
        fig.suptitle(self._title())
        return fig

    def _title(self) -> str:
        return f'{self.kind} model, {self.model.model.params.sprung_mass_kg:g} kg sprung mass'

    @classmethod
    def concatenate(cls, runs) -> 'Run':
        """Return one Run of consecutive runs of the same model (a replay's chunks)."""
        runs = list(runs)
        if not runs:
            raise ValueError('no runs to concatenate')
        first = runs[0]
        return cls(np.concatenate([r.time_s for r in runs]),
                   np.vstack([r.states for r in runs]), np.vstack([r.inputs for r in runs]),
                   first.model, origin_s=first.origin_s, imu_mount_m=first.imu_mount_m,
                   events=runs[-1].events)


class FullVehicleRun(Run):
    """
    A run of a full vehicle (`physics.full_vehicle`, or its nonlinear form): per axle and wheel.

    Its derived outputs: `load_transfer_ratio` (the whole vehicle's: its right tyres' load
    against its left ones'), `<axle>_load_transfer_ratio`, `<wheel>_in_contact` (the linear
    model's: a tyre force above zero, `analysis.metrics.off_road`; the nonlinear model has its
    own) and `tyre_lift_off` (any wheel off the road).
    `figures()` are `analysis.metrics.RunMetrics`' of the body and the whole vehicle's tyres, with
    each axle's peak |LTR| and each wheel's smallest force and lift-offs beside them. Its
    parameters are `Run`'s; `inputs` are the full vehicle's (`input_names`).

    Examples
    --------
    >>> import panhard_ros
    >>> truck = panhard_ros.load_vehicle('three_axle_truck')
    >>> run = panhard_ros.simulate(truck, 'pothole', duration_s=2.0)
    >>> run['front_load_transfer_ratio'].shape, run.input_names[:2]
    ((2001,), ('road_front_left_m', 'road_front_right_m'))

    """

    @property
    def vehicle(self):
        """Return the FullVehicleParameters that ran."""
        return self.model.model.vehicle

    @property
    def input_names(self) -> tuple:
        """Return the inputs' names: the road under each wheel, its rate, the accelerations."""
        return tuple(self.model.model.input_names)

    @property
    def derived_names(self) -> tuple:
        """Return the outputs derived from the model's."""
        v = self.vehicle
        contacts = () if self.model.nonlinear else tuple(f'{w}_in_contact' for w in v.wheel_names)
        return (('load_transfer_ratio',) + tuple(f'{a}_load_transfer_ratio'
                                                 for a in v.axle_names)
                + contacts + ('tyre_lift_off',))

    @property
    def output_names(self) -> tuple:
        """Return every output's name: the model's, then `derived_names`."""
        return tuple(self.model.names) + self.derived_names

    def __repr__(self) -> str:
        """Say what run this is."""
        span = f'{self.time_s[0]:g}..{self.time_s[-1]:g} s' if len(self) else 'empty'
        return (f'<FullVehicleRun {len(self.vehicle.axles)} axles, {len(self)} steps, {span}, '
                f'{len(self.output_names)} outputs>')

    def __getitem__(self, name: str) -> np.ndarray:
        """Return one output, state or input over the run (n,), by name."""
        if name in self.derived_names and name not in self._cache:
            self._cache.update(self._derived(name))
        return super().__getitem__(name)

    def _side_sums(self):
        return tuple(sum(self[name] for name in self.vehicle.tyre_outputs(side))
                     for side in ('left', 'right'))

    def _derived(self, name):
        if name == 'load_transfer_ratio':
            return {name: load_transfer_ratio(*self._side_sums())}
        if name.endswith('_load_transfer_ratio'):
            axle = name[:-len('_load_transfer_ratio')]
            return {name: load_transfer_ratio(self[f'{axle}_tyre_left'],
                                              self[f'{axle}_tyre_right'])}
        if name.endswith('_in_contact'):
            axle, _, side = name[:-len('_in_contact')].rpartition('_')
            return {name: (~off_road(self[f'{axle}_tyre_{side}'])).astype(float)}
        contacts = [self[f'{w}_in_contact'] for w in self.vehicle.wheel_names]
        return {name: (np.min(contacts, axis=0) == 0).astype(float)}

    def figures(self, ltr_threshold: float = LTR_WARNING_THRESHOLD) -> dict:
        """
        Return what the run comes to: the body's, the whole vehicle's, each axle's and wheel's.

        Parameters
        ----------
        ltr_threshold : float, optional
            |LTR| above which time is counted (the whole vehicle's LTR).

        Returns
        -------
        dict
            `analysis.metrics.RunMetrics.figures` with the body's motion and the sums of the
            left and the right tyres' forces (its LTR and lift-off figures the whole
            vehicle's), then `<axle>_peak_abs_load_transfer_ratio`,
            `min_tyre_force_<wheel>_n` and `tyre_lift_offs_<wheel>`; `sprung_pitch_peak_deg`.

        """
        metrics = RunMetrics(self.step_s, ltr_threshold)
        left, right = self._side_sums()
        sums = {'tyre_left': left, 'tyre_right': right}
        metrics.add_outputs({name: sums[name] if name in sums else self[name]
                             for name in OUTPUTS})
        out = metrics.figures()
        for axle in self.vehicle.axle_names:
            out[f'{axle}_peak_abs_load_transfer_ratio'] = float(
                np.abs(self[f'{axle}_load_transfer_ratio']).max())
        for wheel in self.vehicle.wheel_names:
            axle, _, side = wheel.rpartition('_')
            force = self[f'{axle}_tyre_{side}']
            out[f'min_tyre_force_{wheel}_n'] = float(force.min())
            out[f'tyre_lift_offs_{wheel}'] = (
                self.events[f'lift_offs_{wheel}'] if self.model.nonlinear
                else lift_offs(off_road(force)[:, None]))
        if 'sprung_pitch_rad' in self.model.names:
            out['sprung_pitch_peak_deg'] = float(np.degrees(np.abs(
                self['sprung_pitch_rad'] - self['sprung_pitch_rad'][0]).max()))
        return out

    def plot(self, names=('sprung_roll_rad', 'sprung_pitch_rad', 'load_transfer_ratio'),
             fig=None):
        """Plot outputs against time, one axes each (`Run.plot`)."""
        return super().plot(names, fig)

    def _title(self) -> str:
        kind = 'nonlinear' if self.model.nonlinear else 'linear'
        return (f'{kind} full vehicle, {len(self.vehicle.axles)} axles, '
                f'{self.model.model.body.mass_kg:g} kg laden body')
