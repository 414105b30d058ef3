"""
Linear roll-plane models of a Panhard-rod beam-axle vehicle (Yin 1997, section 3.2).

Both models are linearised about the static equilibrium of the symmetric vehicle, small angles.
They are assembled the same way: every spring and damper is a row vector giving its deflection from
the coordinates (and the road inputs), K = sum k v^T v, C = sum c v^T v, and M comes from the
kinematic map of each mass's cg. The 9-DOF model carries the rod as a third body held by two radial
bushings; the 5-DOF model treats the rod as a rigid massless link, i.e. a linear constraint that
eliminates the sprung lateral coordinate.

Road frame (REP 103): origin on the road, on the centreline, under the static axle cg; y left, z
up, roll about +x (positive lifts the left side). Coordinates are displacements from the rest
position: the sprung mass at its reference point P (on the centreline at the rod's joint height,
the nominal roll centre), the axle and the rod at their cgs.

Inputs u = [road_left_m, road_right_m, road_rate_left_m_per_s, road_rate_right_m_per_s,
lateral_acceleration_m_per_s2, then the actuators']; the lateral acceleration is that of the
vehicle (positive to the left, a left turn) and acts as a d'Alembert force -m a_y on every mass.
The actuators (engine.actuators): a force along the Panhard rod between S and E (+ in tension,
pulling S towards E; with a rigid rod it is carried by the rod and does no work), the rod's
extension (its length beyond the passive rod's, with its rate and acceleration: the 5-DOF model's
constraint becomes (d_S - d_E) . n = extension, the 9-DOF model's rod ends move apart along it)
and an anti-roll moment (+ about x on the body, its reaction on the axle).
"""

from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np

from .parameters import ModelOptions, VehicleParameters
from .system import SecondOrderModel

INPUT_NAMES = (
    'road_left_m',
    'road_right_m',
    'road_rate_left_m_per_s',
    'road_rate_right_m_per_s',
    'lateral_acceleration_m_per_s2',
    # The actuators' applied values (engine.actuators): zero is the passive vehicle.
    'panhard_rod_force_n',
    'panhard_rod_extension_m',
    'panhard_rod_extension_rate_m_per_s',
    'panhard_rod_extension_acceleration_m_per_s2',
    'anti_roll_moment_n_m',
)
N_INPUTS = len(INPUT_NAMES)
(ROAD_LEFT, ROAD_RIGHT, RATE_LEFT, RATE_RIGHT, LATERAL_ACCELERATION, ROD_FORCE, ROD_EXTENSION,
 ROD_EXTENSION_RATE, ROD_EXTENSION_ACCELERATION, ANTI_ROLL_MOMENT) = range(N_INPUTS)
# The road and the lateral acceleration come first: what an excitation gives.
N_EXCITATION_INPUTS = LATERAL_ACCELERATION + 1


def full_inputs(u) -> np.ndarray:
    """
    Return inputs with all N_INPUTS columns: rows of excitation only get zero actuation.

    `u` is one input vector or rows of them, N_INPUTS or N_EXCITATION_INPUTS wide (the road
    and the lateral acceleration, as the excitations give them: the passive vehicle).
    """
    u = np.asarray(u, dtype=float)
    if u.shape[-1] == N_INPUTS:
        return u
    if u.shape[-1] != N_EXCITATION_INPUTS:
        raise ValueError(f'inputs have {u.shape[-1]} columns: expected {N_INPUTS} '
                         f'({", ".join(INPUT_NAMES)}) or the first {N_EXCITATION_INPUTS}')
    full = np.zeros(u.shape[:-1] + (N_INPUTS,))
    full[..., :N_EXCITATION_INPUTS] = u
    return full


FORCE_NAMES = (
    'spring_left',
    'spring_right',
    'damper_left',
    'damper_right',
    'tyre_left',
    'tyre_right',
    'tyre_lateral',
    'panhard_rod',
)

# Full coordinates: three per body (lateral, vertical, roll).
_FULL_NAMES = (
    'sprung_y_m',
    'sprung_z_m',
    'sprung_roll_rad',
    'unsprung_y_m',
    'unsprung_z_m',
    'unsprung_roll_rad',
    'rod_y_m',
    'rod_z_m',
    'rod_roll_rad',
)
SPRUNG, UNSPRUNG, ROD = 0, 3, 6


def _point(n_full, body, offset_y, offset_z):
    """
    Map (2 x n) from coordinates to the (y, z) displacement of a point of a body.

    The point lies at (offset_y, offset_z) from the body's reference point; small angles.
    """
    j = np.zeros((2, n_full))
    j[0, body] = 1.0
    j[0, body + 2] = -offset_z
    j[1, body + 1] = 1.0
    j[1, body + 2] = offset_y
    return j


@dataclass(frozen=True)
class Element:
    """A spring-damper: deflection = rows . [q, u] (positive in its force's positive sense)."""

    stiffness: float
    damping: float
    q_row: np.ndarray
    u_row: np.ndarray  # displacement inputs
    u_rate_row: np.ndarray  # rate inputs


def assemble(elements, n_coordinates, n_inputs):
    """
    Return K = sum k v v^T, C = sum c v v^T and the road's input matrix of spring-dampers.

    The input part of each deflection gives the generalised force -k v (v_u . u) - c v (v_u' . u).
    """
    stiffness = np.zeros((n_coordinates, n_coordinates))
    damping = np.zeros((n_coordinates, n_coordinates))
    b_road = np.zeros((n_coordinates, n_inputs))
    for el in elements:
        stiffness += el.stiffness * np.outer(el.q_row, el.q_row)
        damping += el.damping * np.outer(el.q_row, el.q_row)
        b_road -= el.stiffness * np.outer(el.q_row, el.u_row) + el.damping * np.outer(
            el.q_row, el.u_rate_row
        )
    return stiffness, damping, b_road


@dataclass(frozen=True)
class Geometry:
    """Rest positions (road frame) of the points the models use, in m."""

    sprung_reference: Tuple[float, float]
    sprung_cg: Tuple[float, float]
    unsprung_cg: Tuple[float, float]
    rod_axle_joint: Tuple[float, float]
    rod_body_joint: Tuple[float, float]
    rod_direction: Tuple[float, float]  # unit vector from E to S

    @property
    def rod_centre(self):
        """Rest position of the rod's centre."""
        return tuple(0.5 * (a + b) for a, b in zip(self.rod_axle_joint, self.rod_body_joint))


def geometry(p: VehicleParameters) -> Geometry:
    """Rest positions of the model points for parameters `p`."""
    s = p.axle_end_sign
    r0, h = p.unsprung_cg_height_m, p.rod_above_unsprung_cg_m
    a0 = p.rod_installation_angle_rad
    n = (-s * np.cos(a0), np.sin(a0))
    e_joint = (s * p.rod_axle_half_track_m, r0 + h)
    s_joint = (e_joint[0] + p.rod_length_m * n[0], e_joint[1] + p.rod_length_m * n[1])
    # The body is placed from S, as in the kinetostatic model: P is on the cg's axis at S's height.
    reference = (s_joint[0] + s * p.rod_body_half_track_m, s_joint[1])
    return Geometry(
        sprung_reference=reference,
        sprung_cg=(
            reference[0] + p.sprung_cg_lateral_offset_m,
            reference[1] + p.sprung_cg_above_rod_m,
        ),
        unsprung_cg=(0.0, r0),
        rod_axle_joint=e_joint,
        rod_body_joint=s_joint,
        rod_direction=n,
    )


class RollPlaneModel(SecondOrderModel):
    """
    M q'' + C q' + K q = B u + f0, with output maps for positions, accelerations and forces.

    Attributes: `coordinate_names`, `mass`, `damping`, `stiffness` (n x n), `input_matrix` (n x 5),
    `static_force` (n, the payload-offset moment), `elements` (name -> Element in these
    coordinates), `full_map` (9 x n, the three coordinates of each body from q; the rod's rows are
    zero in the 5-DOF     model), and the state space `a`, `b`, `b0` of x = [q, q'].
    """

    input_names = INPUT_NAMES

    def __init__(self, params: VehicleParameters, options: ModelOptions = ModelOptions()):
        self.params = params
        self.options = options
        self.geometry = geometry(params)
        self._assemble()

    # --- assembly -------------------------------------------------------------------------------
    def _assemble(self):
        p, g = self.params, self.geometry
        nf = 9
        ref = g.sprung_reference

        def sprung_point(y, z):
            return _point(nf, SPRUNG, y - ref[0], z - ref[1])

        def axle_point(y, z):
            return _point(nf, UNSPRUNG, y - g.unsprung_cg[0], z - g.unsprung_cg[1])

        zero_u = np.zeros(N_INPUTS)

        def unit(i):
            v = np.zeros(N_INPUTS)
            v[i] = 1.0
            return v

        elements: Dict[str, Element] = {}
        r0 = p.unsprung_cg_height_m
        for side, sign in (('left', 1.0), ('right', -1.0)):
            a_s, a_d, b = (
                sign * p.half_spring_track_m,
                sign * p.half_damper_track_m,
                sign * p.half_tyre_track_m,
            )
            # Suspension: compression = axle point up relative to body point (vertical axes).
            spring = axle_point(a_s, r0)[1] - sprung_point(a_s, r0)[1]
            damper = axle_point(a_d, r0)[1] - sprung_point(a_d, r0)[1]
            elements[f'spring_{side}'] = Element(
                p.spring_rate_n_per_m, 0.0, spring, zero_u, zero_u
            )
            elements[f'damper_{side}'] = Element(0.0, p.damping_n_s_per_m, damper, zero_u, zero_u)
            # Tyre: compression = road up relative to the axle point above the contact patch.
            road, rate = (ROAD_LEFT, RATE_LEFT) if sign > 0 else (ROAD_RIGHT, RATE_RIGHT)
            tyre = -axle_point(b, 0.0)[1]
            elements[f'tyre_{side}'] = Element(
                p.tyre_vertical_stiffness_n_per_m,
                p.tyre_vertical_damping_n_s_per_m,
                tyre,
                unit(road),
                unit(rate),
            )
        # Both tyres laterally: deflection = contact points' lateral displacement (force on the
        # vehicle is -k d).
        elements['tyre_lateral'] = Element(
            2.0 * p.tyre_lateral_stiffness_n_per_m,
            2.0 * p.tyre_lateral_damping_n_s_per_m,
            axle_point(0.0, 0.0)[0],
            zero_u,
            zero_u,
        )

        # Mass: kinematic maps of each cg (lateral, vertical, roll).
        maps = {
            'sprung': (
                np.vstack([sprung_point(*g.sprung_cg), np.eye(nf)[SPRUNG + 2]]),
                (p.sprung_mass_kg, p.sprung_mass_kg, p.sprung_roll_inertia_kg_m2),
            ),
            'unsprung': (
                np.eye(nf)[UNSPRUNG:UNSPRUNG + 3],
                (p.unsprung_mass_kg, p.unsprung_mass_kg, p.unsprung_roll_inertia_kg_m2),
            ),
        }
        nine = self.options.dof == 9
        if nine:
            maps['rod'] = (
                np.eye(nf)[ROD:ROD + 3],
                (p.rod_mass_kg, p.rod_mass_kg, p.rod_roll_inertia_kg_m2),
            )
        mass = sum(j.T @ np.diag(m) @ j for j, m in maps.values())

        # Lateral acceleration: d'Alembert force -m a_y on each mass, lateral.
        b_ay = sum(j.T @ np.array([-m[0], 0.0, 0.0]) for j, m in maps.values())
        # Payload offset: the weight's moment beyond the symmetric vehicle's (about the reference
        # point).
        f0 = np.zeros(nf)
        f0[SPRUNG + 2] = -p.sprung_mass_kg * p.gravity_m_per_s2 * p.sprung_cg_lateral_offset_m

        n_vec = np.array(g.rod_direction)
        j_s = sprung_point(*g.rod_body_joint)
        j_e = axle_point(*g.rod_axle_joint)
        if nine:
            rod_c = g.rod_centre
            for joint, j_body in (('axle', j_e), ('body', j_s)):
                pt = g.rod_axle_joint if joint == 'axle' else g.rod_body_joint
                j_rod = _point(nf, ROD, pt[0] - rod_c[0], pt[1] - rod_c[1])
                # An extension moves the rod's ends apart along it, half each way.
                half = 0.5 if joint == 'body' else -0.5
                for axis, name in ((0, 'y'), (1, 'z')):
                    # Bushing deflection: rod end relative to the body point (force on the body is
                    # +k d).
                    elements[f'bushing_{joint}_{name}'] = Element(
                        p.bushing_stiffness_n_per_m,
                        p.bushing_damping_n_s_per_m,
                        j_rod[axis] - j_body[axis],
                        half * n_vec[axis] * unit(ROD_EXTENSION),
                        half * n_vec[axis] * unit(ROD_EXTENSION_RATE),
                    )
            keep = list(range(nf))
            transform = np.eye(nf)
            extension = np.zeros(nf)
        else:
            # Rigid rod: (d_S - d_E) . n = extension eliminates the sprung lateral coordinate:
            # q_full = T q + t extension.
            constraint = n_vec @ (j_s - j_e)
            keep = [SPRUNG + 1, SPRUNG + 2, UNSPRUNG, UNSPRUNG + 1, UNSPRUNG + 2]
            transform = np.zeros((nf, len(keep)))
            for col, i in enumerate(keep):
                transform[i, col] = 1.0
            transform[SPRUNG, :] = -constraint[keep] / constraint[SPRUNG]
            extension = np.zeros(nf)
            extension[SPRUNG] = 1.0 / constraint[SPRUNG]
            self._constraint = constraint
        # How the rod's extension moves the full coordinates (zero where the rod has bushings).
        self.extension_map = extension
        extension_u = np.outer(extension, unit(ROD_EXTENSION))
        extension_rate_u = np.outer(extension, unit(ROD_EXTENSION_RATE))

        stiffness, damping, b_road = assemble(elements.values(), nf, N_INPUTS)
        if self.options.overturning_moment:
            stiffness[SPRUNG + 2, SPRUNG + 2] -= (
                p.sprung_mass_kg * p.gravity_m_per_s2 * p.sprung_cg_above_rod_m
            )
        b_full = b_road.copy()
        b_full[:, LATERAL_ACCELERATION] += b_ay
        # The actuators. The rod's force T (+ tension): -T n on the body at S, +T n on the axle
        # at E, so Q = -T (J_S - J_E)^T n. The moment: +M on the body's roll, -M on the axle's.
        b_full[:, ROD_FORCE] = -(n_vec @ (j_s - j_e))
        b_full[SPRUNG + 2, ANTI_ROLL_MOMENT] += 1.0
        b_full[UNSPRUNG + 2, ANTI_ROLL_MOMENT] -= 1.0
        # The rigid rod's extension as a prescribed motion: -(K t e + C t e' + M t e'').
        b_full[:, ROD_EXTENSION] -= stiffness @ extension
        b_full[:, ROD_EXTENSION_RATE] -= damping @ extension
        b_full[:, ROD_EXTENSION_ACCELERATION] -= mass @ extension

        t = transform
        self._full = {
            'mass': mass,
            'damping': damping,
            'stiffness': stiffness,
            'input': b_full,
            'static': f0,
        }
        self.full_map = t
        self.coordinate_names = tuple(_FULL_NAMES[i] for i in keep)
        self.mass = t.T @ mass @ t
        self.damping = t.T @ damping @ t
        self.stiffness = t.T @ stiffness @ t
        self.input_matrix = t.T @ b_full
        self.static_force = t.T @ f0
        self.elements = {
            name: Element(el.stiffness, el.damping, el.q_row @ t,
                          el.u_row + el.q_row @ extension_u,
                          el.u_rate_row + el.q_row @ extension_rate_u)
            for name, el in elements.items()
        }
        self.cg_maps = {name: j @ t for name, (j, _) in maps.items()}
        # Each cg's (lateral, vertical, roll) moved by a unit extension of a rigid rod.
        self.cg_extension = {name: j @ extension for name, (j, _) in maps.items()}
        self.masses_kg = {name: m[0] for name, (_, m) in maps.items()}
        self.roll_inertias_kg_m2 = {name: m[2] for name, (_, m) in maps.items()}

        n = len(keep)
        minv = np.linalg.inv(self.mass)
        self.a = np.block(
            [[np.zeros((n, n)), np.eye(n)], [-minv @ self.stiffness, -minv @ self.damping]]
        )
        self.b = np.vstack([np.zeros((n, N_INPUTS)), minv @ self.input_matrix])
        self.b0 = np.concatenate([np.zeros(n), minv @ self.static_force])
        self._check_stable()

    def _check_stable(self):
        eig = np.linalg.eigvalsh(0.5 * (self.stiffness + self.stiffness.T))
        if eig.min() <= 0.0:
            raise ValueError(
                f'stiffness matrix not positive definite (smallest eigenvalue {eig.min():.4g}): '
                'with overturning_moment the roll stiffness must exceed m_s g H'
            )

    # --- derived quantities ---------------------------------------------------------------------
    def static_coordinates(self, u=None) -> np.ndarray:
        """Solve K q = B u + f0 for the static deflection q under constant inputs u."""
        u = np.zeros(N_INPUTS) if u is None else full_inputs(u)
        return np.linalg.solve(self.stiffness, self.input_matrix @ u + self.static_force)

    def output_maps(self):
        """
        Output maps y = C x + D u + e: positions, velocities, accelerations and forces.

        Positions are in the road frame (m, rad); accelerations are inertial (the vehicle's lateral
        acceleration a_y added to the lateral ones); forces in N: springs, dampers and tyres
        positive in compression and including the static share, `tyre_lateral` the road's lateral
        force on both tyres (+ to the left), `panhard_rod` the rod's axial force (positive in
        tension).
        """
        n = self.n_coordinates
        p, g = self.params, self.geometry
        acc_x = self.a[n:]  # q'' = acc_x x + acc_u u + acc_0
        acc_u = self.b[n:]
        acc_0 = self.b0[n:]
        rows, names = [], []

        def add(name, c, d=None, e=0.0):
            names.append(name)
            rows.append(
                (
                    np.asarray(c, float),
                    np.zeros(N_INPUTS) if d is None else np.asarray(d, float),
                    float(e),
                )
            )

        rest = {'sprung': g.sprung_cg, 'unsprung': g.unsprung_cg}
        unit = np.eye(N_INPUTS)
        for body in ('sprung', 'unsprung'):
            j, moved = self.cg_maps[body], self.cg_extension[body]
            for k, axis in enumerate(('y_m', 'z_m', 'roll_rad')):
                e = rest[body][k] if k < 2 else 0.0
                add(f'{body}_{axis}', np.concatenate([j[k], np.zeros(n)]),
                    moved[k] * unit[ROD_EXTENSION], e=e)
            for k, axis in enumerate(('y_m_per_s', 'z_m_per_s', 'roll_rate_rad_per_s')):
                add(f'{body}_v{axis}', np.concatenate([np.zeros(n), j[k]]),
                    moved[k] * unit[ROD_EXTENSION_RATE])
            for k, axis in enumerate(('y_m_per_s2', 'z_m_per_s2', 'roll_rad_per_s2')):
                d = j[k] @ acc_u + moved[k] * unit[ROD_EXTENSION_ACCELERATION]
                if k == 0:
                    d = d + unit[LATERAL_ACCELERATION]
                add(f'{body}_a{axis}', j[k] @ acc_x, d, j[k] @ acc_0)

        weight_s = p.sprung_mass_kg * p.gravity_m_per_s2
        weight_total = sum(self.masses_kg.values()) * p.gravity_m_per_s2
        for name in FORCE_NAMES[:7]:
            el = self.elements[name]
            pos = np.concatenate([el.q_row, np.zeros(n)])
            vel = np.concatenate([np.zeros(n), el.q_row])
            c = el.stiffness * pos + el.damping * vel
            d = el.stiffness * el.u_row + el.damping * el.u_rate_row
            preload = (
                weight_s / 2
                if name.startswith('spring')
                else weight_total / 2 if name in ('tyre_left', 'tyre_right') else 0.0
            )
            if name == 'tyre_lateral':
                c, d = -c, -d
            add(name, c, d, preload)
        add('panhard_rod', *self._rod_tension_map(acc_x, acc_u, acc_0))
        c = np.array([r[0] for r in rows])
        d = np.array([r[1] for r in rows])
        e = np.array([r[2] for r in rows])
        return tuple(names), c, d, e

    def _rod_tension_map(self, acc_x, acc_u, acc_0):
        n = self.n_coordinates
        nvec = np.array(self.geometry.rod_direction)
        if self.options.dof == 9:
            # Force of the body-end bushing on the body, projected on E->S; tension pulls S toward
            # E.
            # (The passive rod's: an actuator's force along it acts beside it.)
            c, d = np.zeros(2 * n), np.zeros(N_INPUTS)
            for axis, name in enumerate(('y', 'z')):
                el = self.elements[f'bushing_body_{name}']
                c -= nvec[axis] * (
                    el.stiffness * np.concatenate([el.q_row, np.zeros(n)])
                    + el.damping * np.concatenate([np.zeros(n), el.q_row])
                )
                d -= nvec[axis] * (el.stiffness * el.u_row + el.damping * el.u_rate_row)
            return c, d, 0.0
        # Rigid rod: the constraint multiplier from the sprung lateral equation of the
        # unconstrained set.
        f, t = self._full, self.full_map
        i = SPRUNG
        row_m = f['mass'][i] @ t
        row_c = f['damping'][i] @ t
        row_k = f['stiffness'][i] @ t
        c = row_m @ acc_x + np.concatenate([row_k, row_c])
        d = row_m @ acc_u - f['input'][i]
        e = row_m @ acc_0 - f['static'][i]
        lam = 1.0 / self._constraint[SPRUNG]
        # Multiplier lambda acts as +lambda n on the body at S: tension = -lambda.
        return -lam * c, -lam * d, -lam * e

    def energy_origin(self):
        """Return x = 0, the symmetric vehicle's static equilibrium: the energy's origin."""
        return 0.0


def load_transfer_ratio(tyre_left_n, tyre_right_n):
    """
    LTR = (F_R - F_L) / (F_R + F_L), in [-1, 1], of scalars or arrays; +-1 is a tyre lifting off.

    The linear model lets a tyre force go negative: that tyre has lifted, so it carries nothing.
    With both tyres off the road (F_R + F_L <= 0) the ratio is undefined and 0 is returned.
    """
    if isinstance(tyre_left_n, float) and isinstance(tyre_right_n, float):
        # Scalars (the node, on every tick) without numpy's per-call cost; the same arithmetic.
        left, right = max(tyre_left_n, 0.0), max(tyre_right_n, 0.0)
        return (right - left) / (left + right) if left + right > 0 else 0.0
    left = np.maximum(tyre_left_n, 0.0)
    right = np.maximum(tyre_right_n, 0.0)
    total = left + right
    return np.where(total > 0, (right - left) / np.where(total > 0, total, 1.0), 0.0)
