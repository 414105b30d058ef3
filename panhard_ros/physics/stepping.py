"""
Time stepping of the discretised roll-plane model.

Two ways through the same discrete model: `Stepper` advances one step at a time (the node), and
`simulate` runs a whole input record at once (replay, studies). `simulate` diagonalises Ad and
solves each mode's first-order recursion as a unit lower-bidiagonal system (BLAS ztbsv, the same
bits as scipy.signal.lfilter without importing scipy.signal), so there is no Python loop per step;
it matches the stepper to rounding. Both take inputs u = [road_left_m, road_right_m,
road_rate_left_m_per_s, road_rate_right_m_per_s, lateral_acceleration_m_per_s2] sampled at the
model's step.
"""

import numpy as np
from scipy.linalg.blas import ztbsv

from .discretize import DiscreteModel
from .roll_plane import full_inputs, N_INPUTS, RollPlaneModel


def discrete_model(model: RollPlaneModel, dt_s: float, hold: str = 'foh') -> DiscreteModel:
    """Exact discretisation of a roll-plane model (its LinearSystem)."""
    return model.system.discretize(dt_s, hold)


class Stepper:
    """State of one simulation advanced by fixed steps; x = [q, q'] about the rest state."""

    def __init__(self, discrete: DiscreteModel, x0, u0=None):
        self.discrete = discrete
        self._matrix = discrete.step_matrix
        nx = discrete.ad.shape[0]
        # The inputs' width: the roll plane's N_INPUTS (rows of excitation only are widened,
        # `full_inputs`), or another model's (a full vehicle's), taken as they are.
        self._nu = nu = discrete.b_current.shape[1]
        self._widen = full_inputs if nu == N_INPUTS else _as_inputs
        self._z = np.zeros(nx + 2 * nu)
        self._out = np.empty(nx)
        self._vector = np.empty(nx + (self.LIFT_MAX_STEPS + 1) * nu)
        self._lifted = {}
        self.reset(x0, u0)

    @property
    def x(self) -> np.ndarray:
        """Return the current state (a view: copy it to keep it)."""
        return self._z[: self._nx]

    @property
    def u(self) -> np.ndarray:
        """Return the input at the current state's time."""
        return self._z[self._nx:self._nx + self._nu]

    @property
    def state_and_input(self) -> np.ndarray:
        """Return [x, u] (a view): what an output equation y = [C D] [x, u] + e multiplies."""
        return self._z[:self._nx + self._nu]

    def reset(self, x0, u0=None):
        """Set the state and the input at its time."""
        self._nx = self.discrete.ad.shape[0]
        self._z[: self._nx] = x0
        self._z[self._nx:self._nx + self._nu] = 0.0 if u0 is None else self._widen(u0)

    def jump_to_input(self, u):
        """Keep the state, take the input u as its time's (a jump over skipped steps)."""
        self.reset(self.x.copy(), u)

    def output_vector(self, system) -> np.ndarray:
        """Return y = [C D] [x, u] + e now (the model's LinearSystem)."""
        return system.output_of(self.state_and_input)

    def set_discrete(self, discrete: DiscreteModel):
        """Change the transition (new parameters or step) keeping the state."""
        if discrete.ad.shape != self.discrete.ad.shape:
            raise ValueError('the new model has a different number of states; reset instead')
        self.discrete = discrete
        self._matrix = discrete.step_matrix
        self._lifted = {}

    def step(self, u_next):
        """Advance one step to the time of input `u_next`; returns the new state (a view)."""
        nx, nu = self._nx, self._nu
        self._z[nx + nu:] = self._widen(u_next)
        np.dot(self._matrix, self._z, out=self._out)
        self._out += self.discrete.constant
        self._z[:nx] = self._out
        self._z[nx:nx + nu] = self._z[nx + nu:]
        return self._z[:nx]

    LIFT_MAX_STEPS = 64

    def advance(self, inputs):
        """
        Take one step per row of `inputs` (the input at the end of each step); return the state.

        The same recurrence as `step`, composed: n steps are one product with the lifted matrix
        [Ad^n | G_0 ... G_n] on [x, u_0, ..., u_n] (G_j = Ad^(n-1-j) B0 + Ad^(n-j) B1), cached
        per n, in runs of at most LIFT_MAX_STEPS steps. It agrees with `step` to rounding.
        """
        self._ticks(self._taken(inputs), (len(inputs),))
        return self._z[:self._nx]

    def _taken(self, inputs):
        """Return the rows an advance takes (a TeeStepper notes them here)."""
        return inputs

    def _ticks(self, inputs, counts, states=None, outputs=None, system=None):
        """
        Take the next counts[j] rows of `inputs` for each j; [x, u] after each into states[j].

        Rows go in runs of at most LIFT_MAX_STEPS from each count's first, one lifted product
        a run; outputs[j] is `system.output_of` states[j]. Every advance goes through here.
        """
        rows = np.asarray(inputs, dtype=float).reshape(-1)
        nx, nu, run = self._nx, self._nu, self.LIFT_MAX_STEPS
        head = nx + nu
        z, out, vector, lifted = self._z, self._out, self._vector, self._lifted
        done = 0
        for j, count in enumerate(counts):
            for first in range(done, done + count, run):
                n = min(run, done + count - first)
                matrix, constant = lifted.get(n) or self._lifted_matrix(n)
                # [x, u_0] and the run's rows in one preallocated vector: one product a run.
                v = vector[:head + n * nu]
                v[:head] = z[:head]
                v[head:] = rows[first * nu:(first + n) * nu]
                np.dot(matrix, v, out=out)
                out += constant
                z[:nx] = out
                z[nx:head] = v[-nu:]
            done += count
            if states is not None:
                states[j] = z[:head]
                if outputs is not None:
                    outputs[j] = system.output_of(states[j])

    def sample(self):
        """Return the current [x, u] as `advance_sampled` gives a sample."""
        return self.state_and_input.copy()

    def advance_sampled(self, inputs, rows):
        """
        Advance as `advance` does; return [x, u] after each of `rows` (indices into `inputs`).

        The trajectory is the same bits whether or not it is sampled: where every sampled row
        ends one of `advance`'s runs (an IMU read at the tick's end) the samples are taken on
        the way; elsewhere they come from a second stepper that starts where this one does and
        steps in runs ending at each sampled row (shorter runs round differently).
        """
        n, run, ends = len(inputs), self.LIFT_MAX_STEPS, list(rows)
        if ends == sorted(set(ends)) and all(row == n - 1 or (row + 1) % run == 0
                                             for row in ends):
            counts = np.diff([-1, *ends, n - 1]).tolist()
            states = np.empty((len(counts), self._nx + self._nu))
            self._ticks(self._taken(inputs), counts, states)
            return list(states[:len(ends)])
        scratch = Stepper.__new__(Stepper)
        scratch.discrete, scratch._matrix, scratch._lifted = (self.discrete, self._matrix,
                                                              self._lifted)
        scratch._nx, scratch._nu, scratch._z = self._nx, self._nu, self._z.copy()
        scratch._widen = self._widen
        scratch._out, scratch._vector = np.empty_like(self._out), self._vector
        samples, done = [], 0
        for row in rows:
            scratch.advance(inputs[done:row + 1])
            done = row + 1
            samples.append(scratch.state_and_input.copy())
        self.advance(inputs)
        return samples

    def advance_ticks(self, inputs, counts, system):
        """
        Advance tick by tick, as `advance` one tick at a time; return [x, u] and y after each.

        Tick j takes the next `counts[j]` rows of `inputs` (0: none); its outputs are
        `system.output_of` its [x, u], as the node evaluates them at its tick. The replay steps
        a block of recorded ticks so, without a Python call per step.
        """
        states = np.empty((len(counts), self._nx + self._nu))
        y = np.empty((len(counts), len(system.e)))
        self._ticks(self._taken(inputs), np.asarray(counts).tolist(), states, y, system)
        return states, y

    def _lifted_matrix(self, n):
        cached = self._lifted.get(n)
        if cached is None:
            d, nu = self.discrete, self._nu
            nx = d.ad.shape[0]
            powers = [np.eye(nx)]
            for _ in range(n):
                powers.append(d.ad @ powers[-1])
            matrix = np.zeros((nx, nx + (n + 1) * nu))
            matrix[:, :nx] = powers[n]
            for j in range(n + 1):
                block = matrix[:, nx + j * nu:nx + (j + 1) * nu]
                if j < n:
                    block += powers[n - 1 - j] @ d.b_current
                if j > 0:
                    block += powers[n - j] @ d.b_next
            constant = sum(powers[k] @ d.constant for k in range(n))
            cached = self._lifted[n] = (matrix, constant)
        return cached


class TeeStepper(Stepper):
    """
    A Stepper that also keeps what it is given, for a second integrator to run the same inputs.

    `events` lists ('reset', x, u) for each reset (the state and the input at its time) and
    ('rows', inputs) for each advance, in order; the caller empties it as it takes them.
    """

    def __init__(self, discrete: DiscreteModel, x0, u0=None):
        self.events = []
        super().__init__(discrete, x0, u0)

    def reset(self, x0, u0=None):
        """Set the state and the input at its time, and note it."""
        super().reset(x0, u0)
        self.events.append(('reset', self.x.copy(), self.u.copy()))

    def _taken(self, inputs):
        """Note the rows an advance takes."""
        rows = np.array(inputs, dtype=float).reshape(-1, self._nu)
        self.events.append(('rows', rows))
        return rows


class ModalFilter:
    """
    Whole-record simulation by modal decomposition of Ad; chunks can be chained (see `run`).

    Complex modes come in conjugate pairs; only one of each pair is filtered and the state is
    rebuilt as the real modes plus twice the real part of the kept complex ones. The record is
    worked through in blocks of CHUNK samples, carrying the modal state from one to the next: the
    arithmetic is the same, but each block's arrays stay in the processor's cache, which makes the
    whole three times faster here than passes over arrays of the record's length.
    """

    CHUNK = 4096

    def __init__(self, discrete: DiscreteModel):
        self.discrete = discrete
        lam, vec = np.linalg.eig(discrete.ad)
        cond = np.linalg.cond(vec)
        if not np.isfinite(cond) or cond > 1e8:
            raise ValueError(
                f'Ad is nearly defective (eigenvector condition {cond:.3g}); use Stepper')
        inv = np.linalg.inv(vec)
        scale = np.max(np.abs(lam))
        real = np.abs(lam.imag) <= 1e-12 * scale
        keep = real | (lam.imag > 0)
        self._lam = lam[keep]
        self._weight = np.where(real[keep], 1.0, 2.0)   # conjugate partner's share
        self._vec = vec[:, keep] * self._weight
        self._inv = inv[keep]
        # Real matrices acting on interleaved (re, im) columns, so that the products are real
        # GEMMs and the results can be viewed as complex without a copy.
        self._drive_current = _interleave_columns((self._inv @ discrete.b_current).T)
        self._drive_next = _interleave_columns((self._inv @ discrete.b_next).T)
        self._drive_constant = _interleave_columns((self._inv @ discrete.constant)[None, :])[0]
        self._rebuild = _interleave_rows(self._vec.T)
        # Each mode's recursion matrix, made once (a chunk's columns are a view of it).
        self._bands = [recursion_band(lam, self.CHUNK) for lam in self._lam]

    def run(self, x0, u):
        """
        Return the states at each input sample: x[0] = x0 at u[0]; x[k+1] from x[k], u[k], u[k+1].

        To continue a run, pass its last state and last input row as the first of the next chunk.
        """
        width = self.discrete.b_current.shape[1]
        u = np.asarray(u, dtype=float)
        if width == N_INPUTS:
            u = full_inputs(u)   # a roll-plane model: rows of excitation get zero actuation
        if u.ndim != 2 or u.shape[1] != width:
            raise ValueError(f'u has shape {u.shape}: expected (samples, {width})')
        n = u.shape[0]
        nx = self.discrete.ad.shape[0]
        x = np.empty((n, nx))
        x[0] = x0
        xi_last = self._inv @ np.asarray(x0, dtype=float)
        for start in range(0, n - 1, self.CHUNK):
            stop = min(start + self.CHUNK, n - 1)
            block = u[start:stop + 1]
            drive = block[:-1] @ self._drive_current
            drive += block[1:] @ self._drive_next
            drive += self._drive_constant
            drive = drive.view(complex)
            m = stop - start
            xi = np.empty((m, len(self._lam)), dtype=complex)
            for i, lam in enumerate(self._lam):
                xi[:, i] = first_order_recursion(lam, drive[:, i], xi_last[i],
                                                 self._bands[i][:, :m])
            xi_last = xi[-1]
            x[start + 1:stop + 1] = xi.view(float) @ self._rebuild
        return x


def recursion_band(lam: complex, n: int) -> np.ndarray:
    """Return L of xi[k] = lam xi[k-1] + drive[k] as L xi = drive, in BLAS band storage (2 x n)."""
    return np.asfortranarray([np.ones(n, dtype=complex), np.full(n, -lam, dtype=complex)])


def first_order_recursion(lam: complex, drive, previous: complex, band=None) -> np.ndarray:
    """
    Return xi[k] = lam xi[k-1] + drive[k] for each k, from xi[-1] = `previous`.

    The unit lower-bidiagonal system L xi = drive solved by BLAS ztbsv: the same operations as
    scipy.signal.lfilter([1], [1, -lam], drive, zi=[lam previous]), so the same bits. `band` is
    `recursion_band(lam, len(drive))`, when made already.
    """
    column = np.array(drive, dtype=complex)
    if not len(column):
        return column
    column[0] += lam * previous
    band = recursion_band(lam, len(column)) if band is None else band
    return ztbsv(1, band, column, lower=1, diag=1, overwrite_x=1)


def _as_inputs(u) -> np.ndarray:
    """Return inputs as floats: a model's own, not the roll plane's."""
    return np.asarray(u, dtype=float)


def _interleave_columns(w):
    """Real (m, 2k) matrix whose column pairs are the real and imaginary parts of w (m, k)."""
    out = np.empty((w.shape[0], 2 * w.shape[1]))
    out[:, 0::2], out[:, 1::2] = w.real, w.imag
    return out


def _interleave_rows(v):
    """Real (2k, n) matrix with Re(xi @ v) = xi.view(float) @ it, for v (k, n)."""
    out = np.empty((2 * v.shape[0], v.shape[1]))
    out[0::2], out[1::2] = v.real, -v.imag
    return out


def simulate(model: RollPlaneModel, u, dt_s, x0=None, hold='foh'):
    """Simulate a record of inputs sampled every dt_s from x0 (default: rest at u[0])."""
    u = full_inputs(u)
    x0 = model.static_state(u[0]) if x0 is None else x0
    return ModalFilter(discrete_model(model, dt_s, hold)).run(x0, u)


def outputs(model: RollPlaneModel, x, u):
    """Evaluate the named outputs, a dict of arrays, for states x and inputs u."""
    system = model.system
    y = system.output(x, full_inputs(u))
    return {name: y[..., i] for i, name in enumerate(system.output_names)}
