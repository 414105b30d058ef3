"""
Named excitation scenarios: the sample streams the excitation node publishes to sim_node.

A scenario combines a road (flat, harmonic, random, pothole or a CSV record) and a lateral
acceleration (none, harmonic, a steady-turn ramp or the CSV's column). `ScenarioSettings` holds
every setting with its unit, range and source, validated on construction, in the same schema form
as the vehicle parameters; `ExcitationSource` turns them into samples: sample k is at scenario
time t_k (k / sample_rate_hz, or the CSV's own times) and carries the road elevation and rate under
each track and the lateral acceleration, SI and REP 103 (+ up, + to the left). Everything is a
function of the settings and the seed, so a scenario replays identically.
"""

from dataclasses import dataclass, fields
import math
import re
from typing import Optional

import numpy as np

from . import deterministic, road
from ..engine.clocked import inputs_on_grid
from ..physics.full_vehicle_parameters import wheel_names_of
from ..physics.parameters import ParameterError, schema, setting, validate, VehicleParameters
from ..physics.parameters import STANDARD_GRAVITY_M_PER_S2

G = STANDARD_GRAVITY_M_PER_S2   # the scenarios' "g" (0.3 g lane change)

# name -> (road, lateral, description)
SCENARIOS = {
    'lane_change': (
        'flat', 'harmonic',
        'harmonic lateral acceleration a sin(2 pi f t), flat road (thesis 3.3.1: 0.3 g, 0.3 Hz)'),
    'steady_turn': (
        'flat', 'ramp',
        'lateral acceleration ramped from 0 to turn.level_m_per_s2, then held; flat road'),
    'harmonic_road': (
        'harmonic', 'none',
        'sinusoidal road, both tracks in phase (bounce) or out of phase (roll) (thesis 3.3.2)'),
    'random_road': (
        'random', 'none',
        'random road: thesis exponential PSD classes with the cross-slope phase, or ISO 8608 A-H '
        'with left/right coherency, at road.speed_m_per_s'),
    'pothole': (
        'pothole', 'none',
        'half-sine pothole(s) of pothole.depth_m and pothole.length_m at pothole.speed_m_per_s '
        'under the '
        'left, right or both tracks (seeds 001/002)'),
    'lane_change_rough_road': (
        'random', 'harmonic',
        'the lane change on the random road (default: the thesis rough road at 110 km/h)'),
    'csv': (
        'csv', 'csv',
        'playback of csv.path: columns time_s, left_m, right_m[, lateral_acceleration_m_per_s2]'),
}
ROAD_CLASSES = tuple(road.THESIS_ROADS) + tuple(road.ISO8608_CLASSES)
SEEDS = 'seeds 001/002'
THESIS = 'Yin 1997'
DEFAULT_RATE_HZ = 200.0
SAMPLES_PER_POTHOLE = 10


@dataclass(frozen=True)
class ScenarioSettings:
    """Every setting of a scenario (SI units); the ROS names put a dot after the group prefix."""

    scenario: str = setting(
        'lane_change_rough_road', '', 'scenario name', 'see SCENARIOS', choices=tuple(SCENARIOS))
    seed: int = setting(
        0, '', 'seed of the random road (same seed, same road)', 'user', low=0)
    sample_rate_hz: float = setting(
        0.0, 'Hz',
        f'samples per second (0: {DEFAULT_RATE_HZ:g} Hz, or enough for {SAMPLES_PER_POTHOLE} '
        'samples across a pothole)', 'user', low=0.0, high=10000.0)
    duration_s: float = setting(
        0.0, 's', 'stop after this much scenario time (0: never)', 'user', low=0.0)
    lateral_amplitude_m_per_s2: float = setting(
        0.3 * G, 'm/s^2', 'lane change amplitude', f'{THESIS}, 3.3.1 (0.3 g)', low=0.0,
        high=2 * G)
    lateral_frequency_hz: float = setting(
        0.3, 'Hz', 'lane change frequency', f'{THESIS}, 3.3.1', low=0.0, low_open=True,
        high=50.0)
    turn_level_m_per_s2: float = setting(
        0.3 * G, 'm/s^2', 'steady-turn level (+ left turn)',
        f'{THESIS}, 2.4 (about 0.3 g: rollover)', low=-2 * G, high=2 * G)
    turn_ramp_s: float = setting(
        5.0, 's', 'time to ramp up to the level', 'assumed', low=0.0, low_open=True,
        high=3600.0)
    turn_start_s: float = setting(1.0, 's', 'start of the ramp', 'assumed', low=0.0)
    road_amplitude_m: float = setting(
        0.01, 'm', 'harmonic road amplitude', 'assumed', low=0.0, high=0.5)
    road_frequency_hz: float = setting(
        1.2, 'Hz', 'harmonic road frequency', 'assumed', low=0.0, low_open=True, high=100.0)
    road_phase: str = setting(
        'out_of_phase', '', 'harmonic road: in_phase or out_of_phase', f'{THESIS}, 3.3.2',
        choices=('in_phase', 'out_of_phase'))
    road_spectrum: str = setting(
        'thesis', '', 'random road spectrum: thesis (eq. 3.25) or iso8608',
        f'{THESIS}, 3.3.2; ISO 8608', choices=('thesis', 'iso8608'))
    road_class: str = setting(
        'rough', '', 'smooth/medium/rough (thesis) or A-H (ISO 8608)',
        f'{THESIS}, Table 3.1; ISO 8608', choices=ROAD_CLASSES)
    road_speed_m_per_s: float = setting(
        110 / 3.6, 'm/s', 'forward speed over the random road', f'{THESIS}, 3.3.2 (110 km/h)',
        low=0.1, high=100.0)
    road_record_s: float = setting(
        120.0, 's', 'length of the random road record, repeated after it', 'assumed', low=1.0,
        high=3600.0)
    road_track_width_m: float = setting(
        2 * VehicleParameters().half_tyre_track_m, 'm',
        'distance between the two tracks (ISO 8608 coherency)', f'{THESIS}, Table 2.2 (2 b)',
        low=0.1, high=5.0)
    pothole_depth_m: float = setting(
        0.025, 'm', 'pothole depth', SEEDS, low=0.0, low_open=True, high=0.5)
    pothole_length_m: float = setting(
        0.2, 'm', 'pothole length along the road (small: 0.2, medium: 0.5)', SEEDS, low=0.0,
        low_open=True, high=10.0)
    pothole_speed_m_per_s: float = setting(
        60 / 3.6, 'm/s', 'forward speed over the pothole (60 or 80 km/h in the seeds)',
        f'{SEEDS} (60 km/h)', low=0.1, high=100.0)
    pothole_side: str = setting(
        'left', '', 'track(s) the pothole is under: left, right or both',
        f'{SEEDS} (eccentric: one side)', choices=('left', 'right', 'both'))
    pothole_wheels: str = setting(
        'track', '', "the wheels that meet the pothole: track (under pothole.side's track, the "
        "roll plane's or a full vehicle's front tracks), or a full vehicle's wheels at once by "
        "the seeds' patterns: I every wheel, III every wheel behind the front axle, V the left "
        "front and the left wheels behind it (excitation_node's axles name them)",
        f'{SEEDS} (seed 002, Table 2: excitations I, III, V)',
        choices=('track', 'I', 'III', 'V'))
    pothole_start_s: float = setting(
        1.0, 's', 'time the tyre reaches the pothole', 'assumed', low=0.0)
    pothole_repeat_s: float = setting(
        0.0, 's', 'period of further potholes (0: one pothole)', 'assumed', low=0.0)
    csv_path: str = setting(
        '', '', 'CSV record: time_s, left_m, right_m[, lateral_acceleration_m_per_s2]', 'user')
    csv_loop: bool = setting(
        False, '', 'repeat the CSV record after its end', 'user', choices=(False, True))

    def __post_init__(self):
        validate(self)
        road_kind = SCENARIOS[self.scenario][0]
        if road_kind == 'random':
            allowed = road.THESIS_ROADS if self.road_spectrum == 'thesis' else road.ISO8608_CLASSES
            if self.road_class not in allowed:
                raise ParameterError(
                    f'road_class = {self.road_class!r} is not a class of road_spectrum = '
                    f'{self.road_spectrum!r}: one of {", ".join(allowed)}')
        if road_kind == 'pothole' and self.pothole_repeat_s and (
                self.pothole_repeat_s <= self.pothole_length_m / self.pothole_speed_m_per_s):
            raise ParameterError(
                f'pothole_repeat_s = {self.pothole_repeat_s} s is shorter than one pothole '
                f'(pothole_length_m / pothole_speed_m_per_s = '
                f'{self.pothole_length_m / self.pothole_speed_m_per_s:.4g} s)')
        if road_kind != 'pothole' and self.pothole_wheels != 'track':
            raise ParameterError(
                f'pothole_wheels = {self.pothole_wheels!r}: a pattern of the pothole scenario '
                f'(scenario = {self.scenario!r})')
        if road_kind == 'csv' and not self.csv_path:
            raise ParameterError("csv_path = '': the csv scenario needs a file")

    @property
    def road_kind(self) -> str:
        """Return the road part of the scenario: flat, harmonic, random, pothole or csv."""
        return SCENARIOS[self.scenario][0]

    @property
    def lateral_kind(self) -> str:
        """Return the lateral part of the scenario: none, harmonic, ramp or csv."""
        return SCENARIOS[self.scenario][1]

    @property
    def track_speed_m_per_s(self) -> float:
        """Return the speed along the tracks: the pothole's, else the random road's (m/s)."""
        return (self.pothole_speed_m_per_s if self.road_kind == 'pothole'
                else self.road_speed_m_per_s)

    @property
    def rate_hz(self) -> float:
        """Return the sample rate in use (resolving sample_rate_hz = 0)."""
        if self.sample_rate_hz > 0:
            return self.sample_rate_hz
        if self.road_kind == 'pothole':
            needed = SAMPLES_PER_POTHOLE * self.pothole_speed_m_per_s / self.pothole_length_m
            return max(DEFAULT_RATE_HZ, 100.0 * math.ceil(needed / 100.0))
        return DEFAULT_RATE_HZ


GROUPS = ('lateral', 'turn', 'road', 'pothole', 'csv')


def ros_name(field_name: str) -> str:
    """ROS parameter name of a setting: road_class -> road.class; top-level names unchanged."""
    group, _, rest = field_name.partition('_')
    return f'{group}.{rest}' if group in GROUPS else field_name


def settings_schema():
    """List the settings' schema rows (see model.parameters.schema) with their ROS names."""
    return [dict(row, ros_name=ros_name(row['name'])) for row in schema(ScenarioSettings)]


def from_ros_names(values) -> ScenarioSettings:
    """Build settings from {ros name: value}; unknown names are refused, naming them."""
    by_ros = {ros_name(f.name): f for f in fields(ScenarioSettings)}
    unknown = sorted(set(values) - set(by_ros))
    if unknown:
        raise ParameterError(f'unknown scenario setting(s) {", ".join(unknown)}')
    out = {}
    for name, value in values.items():
        f = by_ros[name]
        if isinstance(f.default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        out[f.name] = value
    try:
        return ScenarioSettings(**out)
    except ParameterError as exc:
        # Report the settings by the ROS names the user set them by.
        message = str(exc)
        for f in fields(ScenarioSettings):
            message = re.sub(rf'\b{f.name}\b', ros_name(f.name), message)
        raise ParameterError(message) from exc


@dataclass(frozen=True)
class Samples:
    """Samples k0 .. k1-1 of a scenario: times (s from the start) and SI values."""

    time_s: np.ndarray
    left_m: np.ndarray
    right_m: np.ndarray
    left_rate_m_per_s: Optional[np.ndarray]   # None: the source has no rates (CSV)
    right_rate_m_per_s: Optional[np.ndarray]
    lateral_acceleration_m_per_s2: np.ndarray


class ExcitationSource:
    """The sample stream of a scenario, evaluated by sample index."""

    def __init__(self, settings: ScenarioSettings):
        self.settings = settings
        self.rate_hz = settings.rate_hz
        self._record = None
        self._csv = None
        if settings.road_kind == 'random':
            maker = road.thesis_road if settings.road_spectrum == 'thesis' else road.iso8608_road
            self.spectrum = maker(settings.road_class, settings.road_speed_m_per_s,
                                  settings.road_track_width_m, settings.seed)
            self._record = road.synthesize(self.spectrum, settings.road_record_s,
                                           1.0 / self.rate_hz)
        if settings.road_kind == 'csv':
            t, left, right, lateral = deterministic.load_csv(settings.csv_path)
            steps = np.diff(t)
            # A looped record repeats after its span plus one median step.
            self._csv = (t - t[0], left, right, lateral, t[-1] - t[0] + float(np.median(steps)))

    @property
    def sample_count(self) -> Optional[int]:
        """Return the number of samples the scenario has (None: it goes on without end)."""
        s = self.settings
        if self._csv is not None and not s.csv_loop:
            n = len(self._csv[0])
            return min(n, self._count_until(s.duration_s)) if s.duration_s > 0 else n
        return self._count_until(s.duration_s) if s.duration_s > 0 else None

    def count_until(self, time_s: float) -> int:
        """Count the samples at scenario times <= time_s (within the scenario)."""
        n = self._count_until(time_s)
        total = self.sample_count
        return n if total is None else min(n, total)

    def _count_until(self, time_s):
        if time_s < 0:
            return 0
        if self._csv is None:
            return int(math.floor(time_s * self.rate_hz + 1e-9)) + 1
        times, period = self._csv[0], self._csv[4]
        cycles = int((time_s + 1e-9) // period)
        rest = time_s - cycles * period + 1e-9   # the same rounding allowance as k / rate
        return cycles * len(times) + int(np.searchsorted(times, rest, side='right'))

    def times(self, k0: int, k1: int) -> np.ndarray:
        """Scenario times of samples k0 .. k1-1, s."""
        k = np.arange(k0, k1)
        if self._csv is None:
            return k / self.rate_hz
        times, period = self._csv[0], self._csv[4]
        return times[k % len(times)] + (k // len(times)) * period

    def samples(self, k0: int, k1: int) -> Samples:
        """Return samples k0 .. k1-1."""
        s = self.settings
        k = np.arange(k0, k1)
        t = self.times(k0, k1)
        zero = np.zeros(len(k))
        rates = (zero, zero)
        if s.road_kind == 'flat':
            left = right = zero
        elif s.road_kind == 'harmonic':
            left, right, *rates = deterministic.harmonic_road(
                t, s.road_amplitude_m, s.road_frequency_hz, s.road_phase)
        elif s.road_kind == 'random':
            r, i = self._record, k % len(self._record.left_m)
            left, right = r.left_m[i], r.right_m[i]
            rates = (r.left_rate_m_per_s[i], r.right_rate_m_per_s[i])
        elif s.road_kind == 'pothole':
            left, right, *rates = self._potholes(t)
        else:  # csv
            i = k % len(self._csv[0])
            left, right = self._csv[1][i], self._csv[2][i]
            rates = (None, None)
        if s.lateral_kind == 'harmonic':
            lateral = deterministic.harmonic_lateral(
                t, s.lateral_amplitude_m_per_s2, s.lateral_frequency_hz)
        elif s.lateral_kind == 'ramp':
            lateral = deterministic.steady_turn(t, s.turn_level_m_per_s2, s.turn_ramp_s,
                                                s.turn_start_s)
        elif s.lateral_kind == 'csv' and self._csv[3] is not None:
            lateral = self._csv[3][k % len(self._csv[0])]
        else:
            lateral = zero
        return Samples(t, np.asarray(left, float), np.asarray(right, float),
                       None if rates[0] is None else np.asarray(rates[0], float),
                       None if rates[1] is None else np.asarray(rates[1], float),
                       np.asarray(lateral, float))

    def wheel_samples(self, k0: int, k1: int, axles):
        """
        Return (samples, wheels, heights, rates): a pothole pattern's road under every wheel.

        `axles` are a full vehicle's, front to back; `wheels` every wheel's name
        (`<axle>_left`, `<axle>_right`), `heights` and `rates` (n, wheels) the road under each
        (m, m/s): the pothole's half-sine dip under the wheels of `pothole.wheels` at once
        (`excitation.potholes.pattern_wheels`), level elsewhere. `samples` are `samples`'.
        """
        from .potholes import pattern_wheels
        s = self.settings
        samples = self.samples(k0, k1)
        wheels = wheel_names_of(axles)
        moved = pattern_wheels(tuple(axles), s.pothole_wheels)
        dip, _, rate, _ = self._potholes(samples.time_s, 'both')
        on = np.array([w in moved for w in wheels])
        return samples, wheels, np.outer(dip, on), np.outer(rate, on)

    def delayed_wheel_samples(self, k0: int, k1: int, axles, delays_s):
        """
        Return (samples, wheels, heights, rates): the two tracks under every axle, delayed.

        `axles` are a full vehicle's, front to back, `delays_s` each one's distance behind the
        front axle over the speed (`physics.full_vehicle_parameters.FullVehicleParameters
        .axle_delays_s`): under each, the tracks where the front met them that much earlier, on
        the samples' piecewise-linear interpolant, level before the first sample, as sim_node
        delays the front tracks itself (`excitation.wheelbase.track_at`). `rates` (n, wheels)
        are the tracks' rates so delayed, or None for a source without rates.
        """
        from .wheelbase import track_at
        t = self.times(k0, k1)
        first = min(k0, max(0, self.count_until(t[0] - max(delays_s)) - 1)) if len(t) else k0
        history = self.samples(first, k1)   # back to the longest delay before k0
        samples = Samples(*(None if v is None else v[k0 - first:] for v in (
            getattr(history, field.name) for field in fields(Samples))))
        heights, rates = [], []
        for delay in delays_s:
            for side in ('left', 'right'):
                track_rates = getattr(history, f'{side}_rate_m_per_s')
                value, rate = track_at(history.time_s, getattr(history, f'{side}_m'), t - delay,
                                       track_rates)
                heights.append(value)
                rates.append(rate)
        rates = None if history.left_rate_m_per_s is None else np.column_stack(rates)
        return samples, wheel_names_of(axles), np.column_stack(heights), rates

    def model_inputs(self, duration_s: float, step_s: float):
        """
        Return (grid, u): the model's inputs every `step_s` from 0 to `duration_s`.

        As sim_node takes the samples: interpolated linearly between them (the road's rates from
        the samples where the source gives them, else the interpolant's slope).
        """
        n = self.count_until(duration_s)
        samples = self.samples(0, n)
        has_rates = samples.left_rate_m_per_s is not None
        zero = np.zeros(n)
        road = np.column_stack([samples.left_m, samples.right_m,
                                samples.left_rate_m_per_s if has_rates else zero,
                                samples.right_rate_m_per_s if has_rates else zero,
                                np.full(n, 1.0 if has_rates else 0.0)])
        grid = np.arange(0.0, duration_s + 0.5 * step_s, step_s)
        return grid, inputs_on_grid(grid, samples.time_s, road, samples.time_s,
                                    samples.lateral_acceleration_m_per_s2[:, None])

    def _potholes(self, t, side=None):
        s = self.settings
        start = s.pothole_start_s
        if s.pothole_repeat_s > 0:
            # Fold time into the current period: potholes at start, start + T, start + 2T, ...
            n = np.floor(np.maximum(t - start, 0.0) / s.pothole_repeat_s)
            t = t - n * s.pothole_repeat_s
        return deterministic.pothole(t, s.pothole_depth_m, s.pothole_length_m,
                                     s.pothole_speed_m_per_s, start, side or s.pothole_side)

    def describe(self) -> str:
        """Say in one line what the scenario is, with the settings that matter."""
        s = self.settings
        parts = [f'{s.scenario} at {self.rate_hz:g} Hz']
        if s.road_kind == 'harmonic':
            parts.append(f'road {s.road_amplitude_m:g} m at {s.road_frequency_hz:g} Hz '
                         f'{s.road_phase}')
        elif s.road_kind == 'random':
            parts.append(f'{s.road_spectrum} {s.road_class} road at '
                         f'{s.road_speed_m_per_s:g} m/s, seed {s.seed}, {s.road_record_s:g} s '
                         'record')
        elif s.road_kind == 'pothole':
            every = f' every {s.pothole_repeat_s:g} s' if s.pothole_repeat_s else ''
            where = (s.pothole_side if s.pothole_wheels == 'track'
                     else f'pattern {s.pothole_wheels}')
            parts.append(f'{s.pothole_depth_m * 1e3:g} mm x {s.pothole_length_m * 1e3:g} mm '
                         f'pothole ({where}) at {s.pothole_speed_m_per_s:g} m/s from '
                         f'{s.pothole_start_s:g} s{every}')
        elif s.road_kind == 'csv':
            parts.append(f'{s.csv_path} ({len(self._csv[0])} rows'
                         f'{", looped" if s.csv_loop else ""})')
        if s.lateral_kind == 'harmonic':
            parts.append(f'a_y {s.lateral_amplitude_m_per_s2:g} m/s^2 at '
                         f'{s.lateral_frequency_hz:g} Hz')
        elif s.lateral_kind == 'ramp':
            parts.append(f'a_y ramp to {s.turn_level_m_per_s2:g} m/s^2 over {s.turn_ramp_s:g} s '
                         f'from {s.turn_start_s:g} s')
        if s.duration_s:
            parts.append(f'for {s.duration_s:g} s')
        return ', '.join(parts)
