"""
The one set of figures a run is reduced to: roll, ride, load transfer, lift-off, roll centre.

`RunMetrics` takes a run's outputs chunk by chunk (memory flat in the run's length) and gives
the figures by the names the replay's summary.json has always used; the replay, `Run.figures`,
the two models' comparison, the closed loop and the studies all read them from here, so a
figure has one definition: one LTR threshold default, one lift-off rule (`off_road`), one
count of lift-offs (`lift_offs`).
"""

import math

import numpy as np

from .ride import SignalFigures, WeightedSignal
from ..physics.roll_plane import load_transfer_ratio

# |LTR| above which a rollover warning is raised: the default of the node's
# `rollover.ltr_warning_threshold` and the threshold of the studies' `sim_time_above_ltr_0_8_s`.
LTR_WARNING_THRESHOLD = 0.8
# The outputs the figures read, in this order (a block of rows passed to `add` has them so).
OUTPUTS = ('sprung_roll_rad', 'sprung_y_m', 'sprung_z_m', 'sprung_ay_m_per_s2',
           'sprung_az_m_per_s2', 'sprung_aroll_rad_per_s2', 'tyre_left', 'tyre_right')
# Signals with rms and peak: (output, figure prefix, unit in the figure's name).
SIGNALS = (
    ('sprung_roll_rad', 'sprung_roll', 'rad'),
    ('sprung_ay_m_per_s2', 'sprung_lateral_acceleration', 'm_per_s2'),
    ('sprung_az_m_per_s2', 'sprung_vertical_acceleration', 'm_per_s2'),
    ('sprung_aroll_rad_per_s2', 'sprung_roll_acceleration', 'rad_per_s2'),
)
# ISO 2631-1 weighted accelerations: (figure prefix, weighting, output).
WEIGHTED = (('lateral_Wd', 'Wd', 'sprung_ay_m_per_s2'),
            ('vertical_Wk', 'Wk', 'sprung_az_m_per_s2'))
_INDEX = {name: i for i, name in enumerate(OUTPUTS)}


def off_road(tyre_force_n):
    """
    Return where a tyre is off the road: its force at or below zero.

    The nonlinear model's tyre carries exactly zero off the road; the linear model's pulls
    (goes negative) where a wheel would lift. One rule for both, everywhere.
    """
    return np.asarray(tyre_force_n) <= 0.0


def lift_offs(off, off_before=None) -> int:
    """
    Count the starts of a stretch off the road in `off` (steps x tyres, True: off the road).

    `off_before` is each tyre's state at the step before the first (None: on the road), so that
    a record taken in blocks counts as the whole would.
    """
    off = np.asarray(off, bool)
    before = np.zeros((1, off.shape[1]), bool) if off_before is None else np.reshape(
        np.asarray(off_before, bool), (1, off.shape[1]))
    return int(np.count_nonzero(np.diff(np.vstack([before, off]).astype(np.int8), axis=0) == 1))


def lift_off_count(figures: dict, events=None) -> int:
    """
    Return a run's lift-offs, both tyres.

    The nonlinear integrator's located count where it gives its `events` (it sees a bounce
    shorter than a step), else the steps' count (`figures`).
    """
    return (figures['tyre_lift_offs'] if events is None
            else events['lift_offs_left'] + events['lift_offs_right'])


class RunMetrics:
    """
    The figures of a run sampled every `dt_s`, from blocks of consecutive output rows.

    Parameters
    ----------
    dt_s : float
        The step between rows, s.
    ltr_threshold : float
        |LTR| above which time is counted (`time_above_ltr_threshold_s`).
    roll_centres : callable, optional
        Lateral force on the sprung mass (N, array) to roll-centre (y, z) rows from the axle's
        cg (a `RollCentreTable.centres`), with `sprung_mass_kg`: the roll centre's range.
    sprung_mass_kg : float, optional
        The sprung mass, for the lateral force on it (with `roll_centres`).

    """

    def __init__(self, dt_s: float, ltr_threshold: float = LTR_WARNING_THRESHOLD,
                 roll_centres=None, sprung_mass_kg: float = 0.0):
        fs = 1.0 / dt_s
        self.dt_s, self.ltr_threshold = dt_s, ltr_threshold
        self._roll_centres, self._sprung_mass_kg = roll_centres, sprung_mass_kg
        self.signals = {prefix: SignalFigures(fs) for _, prefix, _ in SIGNALS}
        self.weighted = {prefix: WeightedSignal(kind, fs) for prefix, kind, _ in WEIGHTED}
        self.ltr_peak = self.ltr_above_s = self.lift_off_s = 0.0
        self.min_tyre_force_n = math.inf
        self.lift_offs = 0
        self.steps = 0
        self._off = np.zeros(2, bool)   # each side off the road at the last step
        self.rc_min, self.rc_max = np.full(2, np.inf), np.full(2, -np.inf)

    def add(self, y):
        """
        Take consecutive rows of OUTPUTS (n, 8); return their (LTR, roll centres or None).

        The roll centres are (n, 2) rows of (y, z) from the axle's cg, m.
        """
        for name, prefix, _ in SIGNALS:
            self.signals[prefix].add(y[:, _INDEX[name]])
        for prefix, _, name in WEIGHTED:
            self.weighted[prefix].add(y[:, _INDEX[name]])
        left, right = y[:, _INDEX['tyre_left']], y[:, _INDEX['tyre_right']]
        ltr = load_transfer_ratio(left, right)
        if len(ltr):
            self.ltr_peak = max(self.ltr_peak, float(np.abs(ltr).max()))
            self.min_tyre_force_n = min(self.min_tyre_force_n, float(left.min()),
                                        float(right.min()))
        self.ltr_above_s += float(np.count_nonzero(np.abs(ltr) > self.ltr_threshold)) * self.dt_s
        off = np.column_stack([off_road(left), off_road(right)])
        self.lift_off_s += float(np.count_nonzero(off.any(axis=1))) * self.dt_s
        self.lift_offs += lift_offs(off, self._off)
        if len(off):
            self._off = off[-1]
        self.steps += len(ltr)
        rc = None
        if self._roll_centres is not None:
            rc = self._roll_centres(-self._sprung_mass_kg * y[:, _INDEX['sprung_ay_m_per_s2']])
            if len(rc):
                self.rc_min = np.minimum(self.rc_min, rc.min(axis=0))
                self.rc_max = np.maximum(self.rc_max, rc.max(axis=0))
        return ltr, rc

    def add_outputs(self, outputs: dict):
        """Take consecutive rows as named output columns (a dict holding every OUTPUT)."""
        return self.add(np.column_stack([np.asarray(outputs[name], float) for name in OUTPUTS]))

    def figures(self) -> dict:
        """
        Return the figures by name (units in the names), as summary.json has them.

        rms and peak of the roll and of the sprung mass's lateral, vertical and roll
        accelerations; the ISO 2631-1 weighted lateral (Wd) and vertical (Wk) accelerations'
        rms, crest factor, VDV and MTVV; the peak |LTR| and the time above the threshold; the
        time with a wheel off the road, the lift-offs and the smallest tyre force; the roll
        centre's range (with `roll_centres`).
        """
        out = {
            'peak_abs_load_transfer_ratio': self.ltr_peak,
            'time_above_ltr_threshold_s': self.ltr_above_s,
            'ltr_threshold': self.ltr_threshold,
            'time_with_tyre_lift_off_s': self.lift_off_s,
            'tyre_lift_offs': self.lift_offs,
            'min_tyre_force_n': self.min_tyre_force_n if self.steps else None,
        }
        if self._roll_centres is not None:
            out['roll_centre_y_range_m'] = [float(self.rc_min[0]), float(self.rc_max[0])]
            out['roll_centre_z_range_m'] = [float(self.rc_min[1]), float(self.rc_max[1])]
        for _, prefix, unit in SIGNALS:
            out[f'{prefix}_rms_{unit}'] = self.signals[prefix].rms
            out[f'{prefix}_peak_{unit}'] = self.signals[prefix].peak
        out['sprung_roll_peak_deg'] = math.degrees(self.signals['sprung_roll'].peak)
        out['sprung_roll_rms_deg'] = math.degrees(self.signals['sprung_roll'].rms)
        for prefix, _, _ in WEIGHTED:
            fig = self.weighted[prefix].figures
            out[f'iso2631_{prefix}_rms_m_per_s2'] = fig.rms
            out[f'iso2631_{prefix}_crest_factor'] = fig.crest_factor
            out[f'iso2631_{prefix}_vdv_m_per_s1_75'] = fig.vdv
            out[f'iso2631_{prefix}_mtvv_m_per_s2'] = fig.mtvv
        return out
