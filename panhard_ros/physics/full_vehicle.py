"""
The linear full vehicle: a body in heave, sway, roll and pitch on N beam axles (seeds 001/002).

The roll-plane model's physics, axle by axle, on one body. The body (with its payloads, one rigid
mass about their joint cg) moves laterally, vertically, in roll and, with two axles or more, in
pitch; it has no longitudinal or yaw motion. Each axle moves laterally, vertically and in roll;
its springs and dampers act vertically between its corners and the body above them (or the
walking beam of its bogie), its tyres vertically on the road under each wheel and laterally at
the contact, and it is located laterally by a rigid Panhard rod (a constraint, as in the 5-DOF
model) or by a lateral spring and damper. A bogie is a walking beam pivoted on the body, its
pitch a coordinate, carrying two axles by their springs: it shares their load by its lever.

Coordinates are displacements from the design pose, small angles: the pose the heights and the
rod angles describe, the bare chassis (its cg on the centre plane, no payloads) at rest on a
level road, its springs and tyres carrying it with the preloads of its settlement from their free
lengths (`preload_coordinates`). The payloads' weight and an offset cg load it beyond that
(`static_force`), so the rest state is the static solution (`static_state`; zero for the bare
chassis) and every force output is the element's whole force, as in the roll-plane model.

Inputs: the road height under each wheel and its rate, then the lateral and the longitudinal
acceleration of the vehicle (d'Alembert loads: -m a_y on every mass; the body's -m a_x taken by
the axles' longitudinal links at `pitch_centre_height_m`, a pitch moment; the axles' own
longitudinal load transfer is left out). A rigid rod's constraint eliminates the body's
lateral coordinate (the first rod-located axle) or its own axle's (every other one); a one-axle
vehicle then has the 5-DOF model's coordinates.
"""

from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np

from .full_vehicle_parameters import FullVehicleParameters
from .parameters import ModelOptions
from .roll_plane import assemble, Element
from .system import SecondOrderModel

SIDES = (('left', 1.0), ('right', -1.0))
LATERAL_ACCELERATION_INPUT = 'lateral_acceleration_m_per_s2'
LONGITUDINAL_ACCELERATION_INPUT = 'longitudinal_acceleration_m_per_s2'


def input_names(vehicle: FullVehicleParameters) -> Tuple[str, ...]:
    """Return the inputs: every wheel's road height, then their rates, then the accelerations."""
    wheels = vehicle.wheel_names
    return (tuple(f'road_{w}_m' for w in wheels)
            + tuple(f'road_rate_{w}_m_per_s' for w in wheels)
            + (LATERAL_ACCELERATION_INPUT, LONGITUDINAL_ACCELERATION_INPUT))


@dataclass(frozen=True)
class MassProperties:
    """The body with its payloads: mass, cg (x, y, z) and inertia tensor about that cg."""

    mass_kg: float
    cg_m: np.ndarray
    inertia_kg_m2: np.ndarray


def mass_properties(vehicle: FullVehicleParameters) -> MassProperties:
    """
    Combine the body and its payloads into one mass, cg and inertia tensor (x, y, z axes).

    The body's own tensor has its roll and pitch inertias and J_xy (its yaw inertia is not a
    parameter: no yaw motion, left 0); a payload is a uniform box of its size at its cg.
    """
    b = vehicle.body
    parts = [(b.sprung_mass_kg, np.array([0.0, b.sprung_cg_lateral_offset_m,
                                          b.sprung_cg_height_m]),
              np.array([[b.sprung_roll_inertia_kg_m2, b.sprung_roll_pitch_product_kg_m2, 0.0],
                        [b.sprung_roll_pitch_product_kg_m2, b.sprung_pitch_inertia_kg_m2, 0.0],
                        [0.0, 0.0, 0.0]]))]
    for p in vehicle.payloads:
        size2 = np.array([p.length_m, p.width_m, p.height_m]) ** 2
        own = p.mass_kg / 12.0 * np.diag([size2[1] + size2[2], size2[0] + size2[2],
                                          size2[0] + size2[1]])
        parts.append((p.mass_kg, np.array([p.x_m, p.y_m, p.z_m]), own))
    mass = sum(m for m, _, _ in parts)
    cg = sum(m * r for m, r, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, r, own in parts:
        d = r - cg
        inertia += own + m * (d @ d * np.eye(3) - np.outer(d, d))
    return MassProperties(mass, cg, inertia)


class FullVehicleModel(SecondOrderModel):
    """
    M q'' + C q' + K q = B u + f0 of a full vehicle, with its output maps and state space.

    Attributes: `coordinate_names`, `mass`, `damping`, `stiffness`, `input_matrix`,
    `static_force` (the loads beyond the design pose's: payloads, an offset cg), `weight_force`
    (the whole weight), `preload_coordinates`, `elements` (name -> Element in these
    coordinates), `input_names`, `full_coordinate_names` and `full_map` (every body's
    coordinates from q), and the state space `a`, `b`, `b0` of x = [q, q'].
    """

    options = ModelOptions()   # the linear model; a full vehicle has no other options yet

    def __init__(self, vehicle: FullVehicleParameters):
        self.vehicle = vehicle
        self.params = vehicle
        self.body = mass_properties(vehicle)
        self.input_names = input_names(vehicle)
        self.has_pitch = len(vehicle.axles) >= 2
        self._assemble()

    # --- assembly -------------------------------------------------------------------------------
    def _assemble(self):
        v, body = self.vehicle, self.body
        names = ['sprung_y_m', 'sprung_z_m', 'sprung_roll_rad']
        if self.has_pitch:
            names.append('sprung_pitch_rad')
        for a in v.axle_names:
            names += [f'{a}_y_m', f'{a}_z_m', f'{a}_roll_rad']
        names += [f'{b}_pitch_rad' for b in v.bogie_names]
        index = {n: i for i, n in enumerate(names)}
        nf, nu = len(names), len(self.input_names)
        uindex = {n: i for i, n in enumerate(self.input_names)}
        xc, yc, zc = body.cg_m

        def body_point(x, y, z):
            j = np.zeros((2, nf))
            j[0, index['sprung_y_m']] = 1.0
            j[0, index['sprung_roll_rad']] = -(z - zc)
            j[1, index['sprung_z_m']] = 1.0
            j[1, index['sprung_roll_rad']] = y - yc
            if self.has_pitch:
                j[1, index['sprung_pitch_rad']] = -(x - xc)
            return j

        def axle_point(axle, y, z):
            a = v.axle[axle]
            j = np.zeros((2, nf))
            j[0, index[f'{axle}_y_m']] = 1.0
            j[0, index[f'{axle}_roll_rad']] = -(z - a.unsprung_cg_height_m)
            j[1, index[f'{axle}_z_m']] = 1.0
            j[1, index[f'{axle}_roll_rad']] = y - a.centre_y_m
            return j

        def support_point(axle, y, z):
            """Map the point above an axle's corner that its spring and damper act on."""
            x = v.axle[axle].x_m
            carried = v.bogie_of(axle)
            if carried is None:
                return body_point(x, y, z)
            name, bogie = carried
            j = body_point(bogie.pivot_x_m, y, z)
            j[1, index[f'{name}_pitch_rad']] = -(x - bogie.pivot_x_m)
            return j

        def unit(name, scale=1.0):
            row = np.zeros(nu)
            row[uindex[name]] = scale
            return row

        zero_u = np.zeros(nu)
        elements: Dict[str, Element] = {}
        constraints, eliminated = [], []
        self.rod_directions = {}
        for name, a in zip(v.axle_names, v.axles):
            y0, r0 = a.centre_y_m, a.unsprung_cg_height_m
            for side, sign in SIDES:
                ys, yd, yt = (y0 + sign * a.half_spring_track_m, y0 + sign * a.half_damper_track_m,
                              y0 + sign * a.half_tyre_track_m)
                spring = axle_point(name, ys, r0)[1] - support_point(name, ys, r0)[1]
                damper = axle_point(name, yd, r0)[1] - support_point(name, yd, r0)[1]
                elements[f'{name}_spring_{side}'] = Element(a.spring_rate_n_per_m, 0.0, spring,
                                                            zero_u, zero_u)
                elements[f'{name}_damper_{side}'] = Element(0.0, a.damping_n_s_per_m, damper,
                                                            zero_u, zero_u)
                elements[f'{name}_tyre_{side}'] = Element(
                    a.tyre_vertical_stiffness_n_per_m, a.tyre_vertical_damping_n_s_per_m,
                    -axle_point(name, yt, 0.0)[1], unit(f'road_{name}_{side}_m'),
                    unit(f'road_rate_{name}_{side}_m_per_s'))
            elements[f'{name}_tyre_lateral'] = Element(
                2.0 * a.tyre_lateral_stiffness_n_per_m, 2.0 * a.tyre_lateral_damping_n_s_per_m,
                axle_point(name, y0, 0.0)[0], zero_u, zero_u)
            link_z = r0 + a.rod_above_unsprung_cg_m
            if a.lateral_location == 'lateral_spring':
                elements[f'{name}_lateral_link'] = Element(
                    a.lateral_stiffness_n_per_m, a.lateral_damping_n_s_per_m,
                    axle_point(name, y0, link_z)[0] - body_point(a.x_m, y0, link_z)[0],
                    zero_u, zero_u)
                continue
            s, a0 = a.axle_end_sign, a.rod_installation_angle_rad
            n_vec = np.array([-s * np.cos(a0), np.sin(a0)])
            e_joint = np.array([y0 + s * a.rod_axle_half_track_m, link_z])
            s_joint = e_joint + a.rod_length_m * n_vec
            self.rod_directions[name] = n_vec
            constraints.append(n_vec @ (body_point(a.x_m, *s_joint) - axle_point(name, *e_joint)))
            eliminated.append(index['sprung_y_m'] if not eliminated else index[f'{name}_y_m'])

        # Masses: each body's (lateral, vertical, roll[, pitch]) coordinates and inertia.
        mass = np.zeros((nf, nf))
        by, bz, br = (index[n] for n in ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad'))
        mass[by, by] = mass[bz, bz] = body.mass_kg
        rotations = [br] + ([index['sprung_pitch_rad']] if self.has_pitch else [])
        mass[np.ix_(rotations, rotations)] = body.inertia_kg_m2[:len(rotations), :len(rotations)]
        for name, a in zip(v.axle_names, v.axles):
            for axis, m in (('y_m', a.unsprung_mass_kg), ('z_m', a.unsprung_mass_kg),
                            ('roll_rad', a.unsprung_roll_inertia_kg_m2)):
                mass[index[f'{name}_{axis}'], index[f'{name}_{axis}']] = m
        for name, bogie in zip(v.bogie_names, v.bogies):
            mass[index[f'{name}_pitch_rad'], index[f'{name}_pitch_rad']] = \
                bogie.beam_pitch_inertia_kg_m2
        # Loads: the accelerations' d'Alembert forces and gravity: the vehicle's weight, and the
        # design load (the bare chassis, its cg on the centre plane) that the springs' preloads
        # carry in the pose its heights describe.
        g = v.body.gravity_m_per_s2
        b_full = np.zeros((nf, nu))
        weight = np.zeros(nf)
        lateral, longitudinal = (uindex[LATERAL_ACCELERATION_INPUT],
                                 uindex[LONGITUDINAL_ACCELERATION_INPUT])
        b_full[by, lateral] = -body.mass_kg
        weight[bz] = -body.mass_kg * g
        if self.has_pitch:
            b_full[index['sprung_pitch_rad'], longitudinal] = -body.mass_kg * (
                zc - v.body.pitch_centre_height_m)
        for name, a in zip(v.axle_names, v.axles):
            b_full[index[f'{name}_y_m'], lateral] = -a.unsprung_mass_kg
            weight[index[f'{name}_z_m']] = -a.unsprung_mass_kg * g
        design = weight.copy()
        design[bz] = 0.0
        design += body_point(0.0, 0.0, v.body.sprung_cg_height_m)[1] * (
            -v.body.sprung_mass_kg * g)

        stiffness, damping, b_road = assemble(elements.values(), nf, nu)
        b_full += b_road

        # The rigid rods: G q_full = 0, each constraint eliminating one coordinate.
        kept = [i for i in range(nf) if i not in eliminated]
        transform = np.zeros((nf, len(kept)))
        transform[kept, np.arange(len(kept))] = 1.0
        if constraints:
            g_rows = np.array(constraints)
            g_e = g_rows[:, eliminated]
            transform[eliminated] = -np.linalg.solve(g_e, g_rows[:, kept])
            self._constraints = (g_rows, eliminated)
        else:
            self._constraints = None
        t = transform
        self._full = {'mass': mass, 'damping': damping, 'stiffness': stiffness, 'input': b_full,
                      'weight': weight}
        self.full_coordinate_names = tuple(names)
        self.full_map = t
        self.coordinate_names = tuple(names[i] for i in kept)
        self.mass = t.T @ mass @ t
        self.damping = t.T @ damping @ t
        self.stiffness = t.T @ stiffness @ t
        self.input_matrix = t.T @ b_full
        self.static_force = t.T @ (weight - design)
        self.weight_force = t.T @ weight
        self.elements = {name: Element(el.stiffness, el.damping, el.q_row @ t, el.u_row,
                                       el.u_rate_row) for name, el in elements.items()}
        self._index = index
        n = len(kept)
        minv = np.linalg.inv(self.mass)
        self.a = np.block([[np.zeros((n, n)), np.eye(n)],
                           [-minv @ self.stiffness, -minv @ self.damping]])
        self.b = np.vstack([np.zeros((n, nu)), minv @ self.input_matrix])
        self.b0 = np.concatenate([np.zeros(n), minv @ self.static_force])
        eig = np.linalg.eigvalsh(0.5 * (self.stiffness + self.stiffness.T))
        if eig.min() <= 0.0:
            raise ValueError(f'stiffness matrix not positive definite (smallest eigenvalue '
                             f'{eig.min():.4g}): the vehicle is not held in every coordinate')
        # The design pose's settlement from the free one: the elements' preloads are its forces.
        self.preload_coordinates = np.linalg.solve(self.stiffness, t.T @ design)

    # --- derived quantities ---------------------------------------------------------------------
    @property
    def full_mass_matrix(self) -> np.ndarray:
        """Return the mass matrix in every body's coordinates (`full_coordinate_names`)."""
        return self._full['mass']

    def full_coordinates(self, q) -> np.ndarray:
        """Return every body's coordinates (`full_coordinate_names`) from q (rows or one)."""
        return np.asarray(q) @ self.full_map.T

    def static_coordinates(self, u=None) -> np.ndarray:
        """Solve K q = B u + f0: the displacement from the design pose at rest under u."""
        u = np.zeros(len(self.input_names)) if u is None else np.asarray(u, float)
        return np.linalg.solve(self.stiffness, self.input_matrix @ u + self.static_force)

    def settlement_from_free_pose(self, u=None) -> np.ndarray:
        """Return the rest coordinates under u from the free pose (springs and tyres unloaded)."""
        return self.preload_coordinates + self.static_coordinates(u)

    def output_maps(self):
        """
        Output maps y = C x + D u + e: positions, velocities, accelerations and forces.

        Positions in the road frame (m, rad; the body's at its cg with the payloads; a bogie's
        beam its pitch, with its rate and acceleration);
        accelerations inertial (a_y added to the lateral ones); forces in N, each the element's
        whole force: springs, dampers and tyres + in compression, `<axle>_tyre_lateral` the
        road's lateral force on the axle's tyres (+ left), `<axle>_panhard_rod` the rod's axial
        force (+ tension), `<axle>_lateral_link` the lateral spring's and damper's force on the
        body (+ left).
        """
        v = self.vehicle
        n = self.n_coordinates
        nu = len(self.input_names)
        acc_x, acc_u, acc_0 = self.a[n:], self.b[n:], self.b0[n:]
        t = self.full_map
        lateral = self.input_names.index(LATERAL_ACCELERATION_INPUT)
        rows, names = [], []

        def add(name, c, d=None, e=0.0):
            names.append(name)
            rows.append((np.asarray(c, float), np.zeros(nu) if d is None else np.asarray(d, float),
                         float(e)))

        bodies = [('sprung', ('y_m', 'z_m', 'roll_rad') + (('pitch_rad',) if self.has_pitch
                                                           else ()),
                   (self.body.cg_m[1], self.body.cg_m[2], 0.0, 0.0))]
        bodies += [(a, ('y_m', 'z_m', 'roll_rad'), (p.centre_y_m, p.unsprung_cg_height_m, 0.0))
                   for a, p in zip(v.axle_names, v.axles)]
        rate_axes = {'y_m': 'vy_m_per_s', 'z_m': 'vz_m_per_s', 'roll_rad': 'vroll_rate_rad_per_s',
                     'pitch_rad': 'vpitch_rate_rad_per_s'}
        acc_axes = {'y_m': 'ay_m_per_s2', 'z_m': 'az_m_per_s2', 'roll_rad': 'aroll_rad_per_s2',
                    'pitch_rad': 'apitch_rad_per_s2'}
        bodies += [(b, ('pitch_rad',), (0.0,)) for b in v.bogie_names]
        for body, axes, rest in bodies:
            for axis, r in zip(axes, rest):
                j = t[self._index[f'{body}_{axis}']]
                add(f'{body}_{axis}', np.concatenate([j, np.zeros(n)]), e=r)
                add(f'{body}_{rate_axes[axis]}', np.concatenate([np.zeros(n), j]))
                d = j @ acc_u
                if axis == 'y_m':
                    d = d.copy()
                    d[lateral] += 1.0
                add(f'{body}_{acc_axes[axis]}', j @ acc_x, d, j @ acc_0)
        for name, el in self.elements.items():
            c = np.concatenate([el.stiffness * el.q_row, el.damping * el.q_row])
            d = el.stiffness * el.u_row + el.damping * el.u_rate_row
            preload = el.stiffness * (el.q_row @ self.preload_coordinates)
            if name.endswith('_tyre_lateral') or name.endswith('_lateral_link'):
                c, d, preload = -c, -d, -preload
            add(name, c, d, preload)
        for axle, (c, d, e) in self._rod_tension_maps(acc_x, acc_u, acc_0).items():
            add(f'{axle}_panhard_rod', c, d, e)
        return (tuple(names), np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                np.array([r[2] for r in rows]))

    def _rod_tension_maps(self, acc_x, acc_u, acc_0):
        """Return each rod's tension maps: G_E^T lambda = the eliminated rows' residual."""
        if self._constraints is None:
            return {}
        g_rows, eliminated = self._constraints
        f, t = self._full, self.full_map
        rm, rc, rk = (f[key][eliminated] @ t for key in ('mass', 'damping', 'stiffness'))
        c = rm @ acc_x + np.hstack([rk, rc])
        d = rm @ acc_u - f['input'][eliminated]
        e = rm @ acc_0 + rk @ self.preload_coordinates - f['weight'][eliminated]
        solve = np.linalg.inv(g_rows[:, eliminated].T)
        lam_c, lam_d, lam_e = solve @ c, solve @ d, solve @ e
        # lambda acts as +lambda n on the body at S: the tension is -lambda.
        return {axle: (-lam_c[i], -lam_d[i], -lam_e[i])
                for i, axle in enumerate(self.rod_directions)}
