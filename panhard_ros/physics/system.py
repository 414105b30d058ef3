"""
One labelled linear system: x' = A x + B u + b0, y = C x + D u + e, with the names of all three.

What python-control's StateSpace keeps (the matrices and the state, input and output names),
plus the constant terms of a model about its rest state. The node's session, the replay, the
studies and the offline simulator evaluate outputs through it and discretise it for the step.
"""

from dataclasses import dataclass, field
from functools import cached_property
from typing import Tuple

import numpy as np

from .discretize import DiscreteModel, discretize


@dataclass(frozen=True)
class LinearSystem:
    """x' = a x + b u + b0, y = c x + d u + e; `*_names` label x, u and y."""

    a: np.ndarray
    b: np.ndarray
    b0: np.ndarray
    c: np.ndarray
    d: np.ndarray
    e: np.ndarray
    state_names: Tuple[str, ...]
    input_names: Tuple[str, ...]
    output_names: Tuple[str, ...]
    cd: np.ndarray = field(init=False, repr=False)   # [C D]: y = cd [x, u] + e in one product

    def __post_init__(self):
        nx, nu, ny = len(self.state_names), len(self.input_names), len(self.output_names)
        shapes = {'a': (nx, nx), 'b': (nx, nu), 'b0': (nx,), 'c': (ny, nx), 'd': (ny, nu),
                  'e': (ny,)}
        for name, shape in shapes.items():
            if np.shape(getattr(self, name)) != shape:
                raise ValueError(f'{name} has shape {np.shape(getattr(self, name))}: expected '
                                 f'{shape} for {nx} states, {nu} inputs and {ny} outputs')
        object.__setattr__(self, 'cd', np.hstack([self.c, self.d]))

    @property
    def n_states(self) -> int:
        """Return the number of states."""
        return len(self.state_names)

    def index(self, output_name: str) -> int:
        """Return the row of an output."""
        return self.output_names.index(output_name)

    def output(self, x, u, outputs=None) -> np.ndarray:
        """
        Return y for one state and input (1-D) or for rows of them (2-D).

        `outputs` (names) evaluates only those, in that order: less work for long records.
        """
        if outputs is None:
            return np.asarray(x) @ self.c.T + np.asarray(u) @ self.d.T + self.e
        rows = [self.index(name) for name in outputs]
        return np.asarray(x) @ self.c[rows].T + np.asarray(u) @ self.d[rows].T + self.e[rows]

    def output_of(self, state_and_input) -> np.ndarray:
        """Return y from the vector [x, u] (a stepper's `state_and_input`): one product."""
        return self.cd @ state_and_input + self.e

    def discretize(self, dt_s: float, hold: str = 'foh') -> DiscreteModel:
        """Return the exact discretisation for the step `dt_s` (s) and input hold."""
        return discretize(self.a, self.b, self.b0, dt_s, hold)


class SecondOrderModel:
    """
    A model M q'' + C q' + K q = B u + f0 of state x = [q, q']: sizes, rest, system, energy.

    The models give `mass`, `stiffness`, `coordinate_names`, `input_names`, the state space `a`,
    `b`, `b0`, `static_coordinates(u)` and `output_maps()`.
    """

    mass: np.ndarray
    stiffness: np.ndarray

    def static_state(self, u=None) -> np.ndarray:
        """Return the rest state x = [q, 0] under constant inputs u (default: a level road)."""
        return np.concatenate([self.static_coordinates(u), np.zeros(self.n_coordinates)])

    @cached_property
    def system(self) -> LinearSystem:
        """Return the model as one labelled LinearSystem (states [q, q'], inputs, outputs)."""
        names, c, d, e = self.output_maps()
        states = self.coordinate_names + tuple(f'{n}_rate' for n in self.coordinate_names)
        return LinearSystem(self.a, self.b, self.b0, c, d, e, states, tuple(self.input_names),
                            tuple(names))

    @property
    def n_coordinates(self) -> int:
        """Return the number of generalised coordinates."""
        return self.mass.shape[0]

    @property
    def n_states(self) -> int:
        """Return the number of states, 2 n."""
        return 2 * self.n_coordinates

    def energy(self, x) -> np.ndarray:
        """Return kinetic plus elastic energy of state(s) x (..., 2n), J, about `energy_origin`."""
        x = np.asarray(x) - self.energy_origin()
        n = self.n_coordinates
        q, v = x[..., :n], x[..., n:]
        return 0.5 * (np.einsum('...i,ij,...j', v, self.mass, v)
                      + np.einsum('...i,ij,...j', q, self.stiffness, q))

    def energy_origin(self):
        """Return the state the energy is measured from: the rest state on a level road."""
        return self.static_state()
