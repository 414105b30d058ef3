"""
What a re-simulation is reduced to: its figures, its spectra, its time series and its plots.

`Collector` takes the chosen engine's steps from the first input sample on (the time origin),
feeds the one metric set (`analysis.metrics.RunMetrics`) and the Welch estimate, and hands them
on as `Run` chunks. `TimeseriesCsv` writes timeseries.csv (100 Hz) chunk by chunk,
`predicted_psd` sets the model's H S H^T beside the measured spectra (psd.csv), and
`plot_timeseries` / `plot_psd` draw the report's figures on matplotlib's object API.
"""

import csv
import math

import numpy as np

from ..analysis.frequency_response import transfer_matrix
from ..analysis.metrics import lift_offs, off_road, OUTPUTS, RunMetrics
from ..analysis.ride import StreamingWelch
from ..physics.roll_plane import LATERAL_ACCELERATION, load_transfer_ratio, N_INPUTS
from ..run import FullVehicleRun, Run

PSD_SIGNALS = ('sprung_roll_rad', 'sprung_ay_m_per_s2', 'sprung_az_m_per_s2')
PSD_MAX_FREQUENCY_HZ = 30.0   # psd.csv's range: the vehicle's modes and a little beyond
# Titles and units of the PSD plots: (title, PSD unit).
PSD_LABELS = {
    'sprung_roll_rad': ('sprung roll angle', 'rad^2/Hz'),
    'sprung_ay_m_per_s2': ('sprung lateral acceleration', '(m/s^2)^2/Hz'),
    'sprung_az_m_per_s2': ('sprung vertical acceleration', '(m/s^2)^2/Hz'),
}
CSV_COLUMNS = ('time_s', 'road_left_m', 'road_right_m', 'lateral_acceleration_m_per_s2',
               'sprung_roll_rad', 'sprung_y_m', 'sprung_ay_m_per_s2', 'sprung_az_m_per_s2',
               'load_transfer_ratio', 'roll_centre_y_m', 'roll_centre_z_m', 'stamp_s')
CSV_ROW = '%.6f' + ',%.9g' * (len(CSV_COLUMNS) - 2) + ',%.6f\r\n'
CSV_PERIOD_S = 0.01
_INDEX = {name: i for i, name in enumerate(OUTPUTS)}


class Chunk:
    """Consecutive re-simulated steps: a `Run` and what the figures made of them."""

    def __init__(self, run: Run, stamp_s, outputs, ltr, roll_centres):
        self.run = run
        self.stamp_s = stamp_s                 # (n,) the steps' stamps, s
        self.outputs = outputs                 # (n, 8) analysis.metrics.OUTPUTS
        self.load_transfer_ratio = ltr         # (n,)
        self.roll_centres = roll_centres       # (n, 2) y, z from the axle's cg, m


class Collector:
    """
    The chosen engine's sink: metrics and spectra from the time origin on, and the chunks.

    `origin_s` (the first input sample's stamp) is set by the replay as it finds it; steps
    before it (the idle time before the excitation) are left out.
    """

    reports = True

    def __init__(self, dt_s, built, ltr_threshold, keep_chunks=True):
        fs = 1.0 / dt_s
        self.dt_s = dt_s
        self.full_vehicle = built.full_vehicle
        if self.full_vehicle:   # the whole vehicle's figures, each axle's and wheel's beside
            self.metrics = RunMetrics(dt_s, ltr_threshold)
            self.wheels = WheelFigures(built.model.vehicle)
        else:
            self.metrics = RunMetrics(dt_s, ltr_threshold, built.table.centres,
                                      built.model.params.sprung_mass_kg)
        self.welch = StreamingWelch(n_inputs(built) + len(PSD_SIGNALS), fs,
                                    segment=int(round(8.0 * fs)),
                                    max_frequency_hz=PSD_MAX_FREQUENCY_HZ)
        self.origin_s = None
        self.keep_chunks = keep_chunks
        self.pending = []

    @property
    def steps(self) -> int:
        """Return the steps taken into the figures."""
        return self.metrics.steps

    def add(self, grid_s, u, x, y, built):
        """Take consecutive steps: stamps (s), inputs, states, OUTPUTS rows, the model."""
        if self.origin_s is None:
            return
        first = int(np.searchsorted(grid_s, self.origin_s - 1e-9))
        grid_s, u, x, y = grid_s[first:], u[first:], x[first:], y[first:]
        if not len(grid_s):
            return
        self.welch.add(np.hstack([u, y[:, [_INDEX[n] for n in PSD_SIGNALS]]]))
        ltr, rc = self.metrics.add(y)
        if self.full_vehicle:
            self.wheels.add(built, x, u)
            rc = roll_centres(built, y)
        if self.keep_chunks:
            run = (FullVehicleRun if self.full_vehicle else Run)(
                grid_s - self.origin_s, x, u, built, origin_s=self.origin_s)
            for i, name in enumerate(OUTPUTS):   # already evaluated: the Run need not again
                if name in built.names:   # (a full vehicle's tyre_left: the side's sum)
                    run._cache[name] = y[:, i]
            self.pending.append(Chunk(run, grid_s, y, ltr, rc))

    def figures(self) -> dict:
        """Return what the steps come to: RunMetrics' figures, a full vehicle's per wheel."""
        figures = self.metrics.figures()
        if self.full_vehicle:
            figures.update(self.wheels.figures())
        return figures

    def take(self) -> list:
        """Return the chunks since the last call."""
        chunks, self.pending = self.pending, []
        return chunks


class WheelFigures:
    """A full vehicle's figures per axle and wheel, step by step (`FullVehicleRun.figures`')."""

    def __init__(self, vehicle):
        self.vehicle = vehicle
        self.tyres = [f'{axle}_tyre_{side}' for axle in vehicle.axle_names
                      for side in ('left', 'right')]
        self.ltr_peak = dict.fromkeys(vehicle.axle_names, 0.0)
        self.min_force = dict.fromkeys(vehicle.wheel_names, math.inf)
        self.lift_offs = dict.fromkeys(vehicle.wheel_names, 0)
        self._off = np.zeros(len(self.tyres), bool)

    def add(self, built, x, u):
        """Take consecutive steps' states and inputs."""
        forces = built.system.output(x, u, outputs=self.tyres)
        for i, axle in enumerate(self.vehicle.axle_names):
            ltr = load_transfer_ratio(forces[:, 2 * i], forces[:, 2 * i + 1])
            self.ltr_peak[axle] = max(self.ltr_peak[axle], float(np.abs(ltr).max()))
        off = off_road(forces)
        for j, wheel in enumerate(self.vehicle.wheel_names):
            self.min_force[wheel] = min(self.min_force[wheel], float(forces[:, j].min()))
            self.lift_offs[wheel] += lift_offs(off[:, j:j + 1], self._off[j:j + 1])
        self._off = off[-1]

    def figures(self) -> dict:
        """Return each axle's peak |LTR|, each wheel's smallest force (N) and lift-offs."""
        out = {f'{axle}_peak_abs_load_transfer_ratio': peak
               for axle, peak in self.ltr_peak.items()}
        out.update({f'min_tyre_force_{wheel}_n': force for wheel, force in self.min_force.items()})
        out.update({f'tyre_lift_offs_{wheel}': n for wheel, n in self.lift_offs.items()})
        return out


def n_inputs(built) -> int:
    """Return how many inputs a model takes (a roll plane's N_INPUTS, a full vehicle's)."""
    return len(built.model.input_names) if built.full_vehicle else N_INPUTS


def roll_centres(built, y):
    """
    Return (n, 2) roll centres (y, z) from the axle's cg for OUTPUTS rows `y`.

    The roll plane's kinetostatic one at the sprung mass's lateral load; a full vehicle's front
    axle's geometric one (`AxleParameters.roll_centre_offset_m`, fixed on the axle).
    """
    if built.full_vehicle:
        return np.tile(built.model.vehicle.axles[0].roll_centre_offset_m, (len(y), 1))
    return built.table.centres(-built.model.params.sprung_mass_kg
                               * y[:, _INDEX['sprung_ay_m_per_s2']])


def csv_inputs(built) -> tuple:
    """Return the input columns of timeseries.csv's road_left_m, road_right_m and a_y."""
    if built.full_vehicle:   # the front wheels' road
        names = built.model.input_names
        return (names.index(f'road_{built.model.vehicle.axle_names[0]}_left_m'),
                names.index(f'road_{built.model.vehicle.axle_names[0]}_right_m'),
                names.index('lateral_acceleration_m_per_s2'))
    return 0, 1, LATERAL_ACCELERATION


class Discard:
    """The sink of the engine whose steps are not reported (only its deviation is)."""

    reports = False   # nothing to make for it

    @staticmethod
    def add(grid_s, u, x, y, built):
        """Drop them."""


class TimeseriesCsv:
    """timeseries.csv, every CSV_PERIOD_S from the time origin, written chunk by chunk."""

    def __init__(self, path, dt_s):
        self.decimate = max(1, int(round(CSV_PERIOD_S / dt_s)))
        self.steps = self.rows = 0
        self._file = open(path, 'w', newline='')
        csv.writer(self._file).writerow(CSV_COLUMNS)

    def add(self, chunk: Chunk):
        """Write the rows of a chunk that fall on the CSV's grid."""
        start = (self.decimate - self.steps % self.decimate) % self.decimate
        self.steps += len(chunk.stamp_s)
        j = slice(start, None, self.decimate)
        u, y, rc = chunk.run.inputs, chunk.outputs, chunk.roll_centres
        left, right, lateral = csv_inputs(chunk.run.model)
        table = np.column_stack([
            chunk.run.time_s[j], u[j, left], u[j, right], u[j, lateral],
            y[j, _INDEX['sprung_roll_rad']], y[j, _INDEX['sprung_y_m']],
            y[j, _INDEX['sprung_ay_m_per_s2']], y[j, _INDEX['sprung_az_m_per_s2']],
            chunk.load_transfer_ratio[j], rc[j, 0], rc[j, 1], chunk.stamp_s[j]])
        self.rows += len(table)
        self._file.write(''.join(CSV_ROW % tuple(row) for row in table.tolist()))

    def close(self):
        """Finish the file."""
        self._file.close()


def predicted_psd(welch: StreamingWelch, built, max_frequency_hz=PSD_MAX_FREQUENCY_HZ):
    """
    Return psd.csv's rows: each PSD_SIGNAL's measured and predicted spectrum, per frequency.

    The prediction is H S H^T of the inputs' measured cross-spectra S through the model's
    transfer matrix H (the nonlinear model's: its small-motion limit, the linear 5-DOF model
    with the overturning moment).
    """
    s = welch.csd()
    freq = welch.frequency_hz
    keep = (freq > 0) & (freq <= max_frequency_hz)
    n = n_inputs(built)
    linear = built.small_motion_model
    h, hnames = transfer_matrix(linear, freq[keep])
    predicted = {}
    for name in PSD_SIGNALS:
        hi = h[:, hnames.index(name), :]
        predicted[name] = np.einsum('fi,fij,fj->f', hi, s[keep][:, :n, :n],
                                    np.conj(hi)).real
    rows = []
    for j, f in enumerate(freq[keep]):
        row = {'frequency_hz': f}
        for i, name in enumerate(PSD_SIGNALS):
            row[f'{name}_measured_psd'] = s[keep][j, n + i, n + i].real
            row[f'{name}_predicted_psd'] = predicted[name][j]
        rows.append(row)
    return rows


def write_psd_csv(path, rows):
    """Write psd.csv (nothing if there are no rows)."""
    if rows:
        with open(path, 'w', newline='') as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


def read_timeseries(path, rows_written, max_points=20000):
    """Read timeseries.csv back thinned to at most `max_points` rows: columns by name."""
    stride = max(1, rows_written // max_points)
    with open(path, newline='') as f:
        rows = [r for i, r in enumerate(csv.DictReader(f)) if i % stride == 0]
    return {name: np.array([float(r[name]) for r in rows]) for name in CSV_COLUMNS} if rows \
        else None


def plot_timeseries(columns, threshold, fig=None):
    """Draw roll, lateral acceleration and LTR over time (columns of timeseries.csv)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(10, 7)) if fig is None else fig
    ax = fig.subplots(3, 1, sharex=True)
    t = columns['time_s']
    fig.suptitle('Re-simulated response over the excitation (time 0: first input sample)')
    ax[0].plot(t, np.degrees(columns['sprung_roll_rad']))
    ax[0].set(ylabel='sprung roll (deg)', title='sprung mass roll angle')
    ax[1].plot(t, columns['sprung_ay_m_per_s2'])
    ax[1].set(ylabel='lateral acc. (m/s^2)', title='sprung mass lateral acceleration')
    ax[2].plot(t, columns['load_transfer_ratio'], label='LTR')
    for sign in (1, -1):
        ax[2].axhline(sign * threshold, color='tab:red', linestyle='--', linewidth=1,
                      label=f'warning threshold |LTR| = {threshold:g}' if sign > 0 else None)
    ax[2].set(ylabel='LTR (-)', xlabel='time from the first input sample (s)',
              title='lateral load transfer ratio (F_right - F_left) / (F_right + F_left)')
    ax[2].legend(loc='upper right')
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def plot_psd(psd_rows, fig=None):
    """Draw each PSD_SIGNAL's re-simulated and predicted spectrum (psd.csv's rows)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(13, 3.8)) if fig is None else fig
    ax = fig.subplots(1, len(PSD_SIGNALS))
    f = np.array([r['frequency_hz'] for r in psd_rows])
    for a, name in zip(ax, PSD_SIGNALS):
        title, unit = PSD_LABELS[name]
        measured = [r[f'{name}_measured_psd'] for r in psd_rows]
        predicted = [r[f'{name}_predicted_psd'] for r in psd_rows]
        # Log scale where there is something to show (a signal the inputs do not excite has a
        # PSD of zero).
        plot = a.semilogy if max(measured + predicted) > 0 else a.plot
        plot(f, measured, label='re-simulated')
        plot(f, predicted, '--', label='model H S H^T')
        a.set(xlabel='frequency (Hz)', ylabel=f'PSD ({unit})', title=title)
        a.grid(True, which='both', alpha=0.3)
    ax[0].legend()
    fig.suptitle('Power spectral densities over the excitation (Welch, 8 s segments)')
    fig.tight_layout()
    return fig
