"""
The nonlinear full vehicle: the roll-plane nonlinear model's physics on every axle of one body.

The linear full vehicle's bodies (`physics.full_vehicle`: the body with its payloads in sway,
heave, roll and pitch, each beam axle in sway, heave and roll, each bogie's walking beam in
pitch) with the nonlinear roll plane's element laws (`physics.nonlinear`): the Panhard rods rigid
links at any angle, the springs and dampers along their own axes from their tops on the body
(`spring_top_height_m`, at the body's +-half track) to the axle, their preloads and stops, every
tyre a unilateral contact with its lateral spring to an anchor and friction, the lift-offs and
landings located. Roll is exact; pitch enters linearly (a body point at x moves vertically by
-(x - x_ref) pitch), as the body has no longitudinal motion: the small-pitch model, whose energy
is exact for it.

Coordinates are absolute (road frame, REP 103), chosen so that the rods need no multipliers:
with a rod-located axle, the first one carries the body (its y, z, roll and rod angle, then the
body's roll and pitch: a one-axle vehicle has the 5-DOF model's coordinates, in its order) and
every other rod-located axle hangs from the body by its rod (its rod angle and roll); an axle on
lateral springs has its y, z and roll; without rods the body has its cg's y and z. State x =
[q, q', each tyre's anchor y].

The design pose (the reference geometry, the bare chassis at rest) is an equilibrium: each
element's preload there is the linear full vehicle's, corrected to the nonlinear geometry's
balance by the least change (`design_preloads`), and the free lengths follow. Inputs are the
linear full vehicle's (`full_vehicle.input_names`).
"""

import copy
from functools import lru_cache
import math
from typing import NamedTuple

import numpy as np

from .full_vehicle import FullVehicleModel, input_names, mass_properties
from .full_vehicle_parameters import FullVehicleParameters
from .nonlinear import method_code


@lru_cache(maxsize=None)
def _kernel():
    """Import the compiled kernel on first use (numba's import costs about a second)."""
    from . import full_vehicle_kernel
    return full_vehicle_kernel


SIDES = ('left', 'right')


class _Points:
    """The point table being built: each point a row of `full_vehicle_kernel`'s layout."""

    def __init__(self):
        self.rows = []

    def add(self, translations=(-1, -1), shears=(), levers=()) -> int:
        k = _kernel()
        row = np.zeros(k.POINT_FIELDS)
        row[k.P_TY], row[k.P_TZ] = translations
        row[[k.P_SHEAR_A, k.P_SHEAR_B]] = -1.0
        for i, (a, coef) in enumerate(shears):
            row[k.P_SHEAR_A + 2 * i], row[k.P_SHEAR_A_COEF + 2 * i] = a, coef
        if len(levers) > k.MAX_LEVERS:
            raise ValueError(f'a point with {len(levers)} levers (at most {k.MAX_LEVERS})')
        row[k.P_LEVERS] = len(levers)
        for i, (a, sign, ry, rz) in enumerate(levers):
            row[k.P_LEVER0 + 4 * i:k.P_LEVER0 + 4 * i + 4] = (a, sign, ry, rz)
        self.rows.append(row)
        return len(self.rows) - 1


def _local_row(frame: int, r, shears) -> np.ndarray:
    """Return a point's row in `Data.locals`: its frame, lever and up to two shears."""
    k = _kernel()
    row = np.zeros(k.LOCAL_FIELDS)
    row[k.L_FRAME], row[k.L_Y], row[k.L_Z] = frame, r[0], r[1]
    row[[k.L_SHEAR_A, k.L_SHEAR_B]] = -1.0
    if len(shears) > 2:
        raise ValueError(f'a point with {len(shears)} shears (at most 2)')
    for i, (a, coef) in enumerate(shears):
        row[k.L_SHEAR_A + 2 * i], row[k.L_SHEAR_A_COEF + 2 * i] = a, coef
    return row


class FramePoint(NamedTuple):
    """A point fixed on a frame: its lever from the frame's origin (unrotated) and its shears."""

    frame: int
    r: tuple
    shears: tuple = ()

    def then(self, shears=()) -> 'FramePoint':
        """Return this point with more shears."""
        return FramePoint(self.frame, self.r, self.shears + tuple(shears))


class Chain(NamedTuple):
    """A point's kinematics before it is a row: translations, shears and levers."""

    translations: tuple
    shears: tuple
    levers: tuple

    def then(self, *levers, shears=()) -> 'Chain':
        """Return this chain extended by levers (and shears)."""
        return Chain(self.translations, self.shears + tuple(shears), self.levers + levers)


class NonlinearFullVehicleModel:
    """The nonlinear full vehicle of one FullVehicleParameters (see the module)."""

    def __init__(self, vehicle: FullVehicleParameters):
        self.vehicle = self.params = v = vehicle
        self.linear = FullVehicleModel(vehicle)
        self.body = mass_properties(vehicle)
        self.input_names = input_names(vehicle)
        self.n_inputs = len(self.input_names)
        self.n_axles = len(v.axles)
        self.n_tyres = 2 * self.n_axles
        self.has_pitch = self.linear.has_pitch
        self._build()
        self._work = self.make_work()

    # --- kinematics -----------------------------------------------------------------------------
    def _build(self):
        v, k = self.vehicle, _kernel()
        rods = [i for i, a in enumerate(v.axles) if a.lateral_location == 'panhard_rod']
        self.base_axle = base = rods[0] if rods else None
        names, design = [], []

        def coordinate(name, value):
            names.append(name)
            design.append(value)
            return len(names) - 1

        xc, yc, zc = self.body.cg_m
        idx = {}
        if base is not None:
            a, name = v.axles[base], v.axle_names[base]
            idx[name] = (coordinate(f'{name}_y_m', a.centre_y_m),
                         coordinate(f'{name}_z_m', a.unsprung_cg_height_m),
                         coordinate(f'{name}_roll_rad', 0.0),
                         coordinate(f'{name}_rod_angle_rad', a.rod_installation_angle_rad))
            roll = coordinate('sprung_roll_rad', 0.0)
        else:
            body_y = coordinate('sprung_y_m', yc)
            body_z = coordinate('sprung_z_m', zc)
            roll = coordinate('sprung_roll_rad', 0.0)
        pitch = coordinate('sprung_pitch_rad', 0.0) if self.has_pitch else -1
        for i, (name, a) in enumerate(zip(v.axle_names, v.axles)):
            if i == base:
                continue
            if a.lateral_location == 'panhard_rod':
                idx[name] = (coordinate(f'{name}_rod_angle_rad', a.rod_installation_angle_rad),
                             coordinate(f'{name}_roll_rad', 0.0))
            else:
                idx[name] = (coordinate(f'{name}_y_m', a.centre_y_m),
                             coordinate(f'{name}_z_m', a.unsprung_cg_height_m),
                             coordinate(f'{name}_roll_rad', 0.0))
        bogie_pitch = {b: coordinate(f'{b}_pitch_rad', 0.0) for b in v.bogie_names}
        self.coordinate_names = tuple(names)
        self.n_coordinates = n = len(names)
        self.n_states = 2 * n + self.n_tyres
        self.state_names = (self.coordinate_names
                            + tuple(f'{c}_rate' for c in self.coordinate_names)
                            + tuple(f'tyre_anchor_{w}_y_m' for w in v.wheel_names))
        self.design_coordinates = np.array(design)

        def rod_joints(a):
            """Return E (axle-local, from its cg) and S (reference pose, road frame)."""
            s, a0 = a.axle_end_sign, a.rod_installation_angle_rad
            e_local = np.array([s * a.rod_axle_half_track_m, a.rod_above_unsprung_cg_m])
            e_ref = np.array([a.centre_y_m, a.unsprung_cg_height_m]) + e_local
            s_ref = e_ref + a.rod_length_m * np.array([-s * math.cos(a0), math.sin(a0)])
            return e_local, s_ref

        if base is not None:
            a = v.axles[base]
            y_b, z_b, roll_b, rod_b = idx[v.axle_names[base]]
            e_local, s_ref = rod_joints(a)
            s = a.axle_end_sign
            body_origin = Chain((y_b, z_b), (),
                                ((roll_b, 1.0, *e_local),
                                 (rod_b, -s, -s * a.rod_length_m, 0.0)))
            body_ref, x_ref = s_ref, a.x_m
        else:
            body_origin = Chain((body_y, body_z), (), ())
            body_ref, x_ref = np.array([yc, zc]), xc

        # Frames: the body and each axle, each an origin (a chain) turned by one angle.
        frames = [(body_origin, roll)]

        def chain_of(point: FramePoint) -> Chain:
            origin, angle = frames[point.frame]
            return origin.then((angle, 1.0, *point.r), shears=point.shears)

        def body_point(x, y, z) -> FramePoint:
            shears = ((pitch, -(x - x_ref)),) if pitch >= 0 else ()
            return FramePoint(0, (y - body_ref[0], z - body_ref[1]), shears)

        def support_point(axle, y, z) -> FramePoint:
            x = v.axle[axle].x_m
            carried = v.bogie_of(axle)
            if carried is None:
                return body_point(x, y, z)
            bogie_name, bogie = carried
            return body_point(bogie.pivot_x_m, y, z).then(
                shears=((bogie_pitch[bogie_name], -(x - bogie.pivot_x_m)),))

        axle_frames = {}
        for i, (name, a) in enumerate(zip(v.axle_names, v.axles)):
            if i == base or a.lateral_location != 'panhard_rod':
                ty, tz, roll_a = idx[name][:3]
                origin, offset = Chain((ty, tz), (), ()), np.zeros(2)
            else:
                rod_a, roll_a = idx[name]
                offset, s_ref = rod_joints(a)
                s = a.axle_end_sign
                origin = chain_of(body_point(a.x_m, *s_ref)).then(
                    (rod_a, -s, s * a.rod_length_m, 0.0))
            frames.append((origin, roll_a))
            axle_frames[name] = (len(frames) - 1, roll_a, offset)

        def axle_point(axle, r) -> FramePoint:
            frame, _, origin = axle_frames[axle]
            return FramePoint(frame, (r[0] - origin[0], r[1] - origin[1]))

        table = _Points()
        locals_ = []

        def add_chain(chain: Chain) -> int:
            locals_.append(_local_row(-1, (0.0, 0.0), ()))
            return table.add(chain.translations, chain.shears, chain.levers)

        def add(point: FramePoint) -> int:
            chain = chain_of(point)
            locals_.append(_local_row(point.frame, point.r, point.shears))
            return table.add(chain.translations, chain.shears, chain.levers)

        rows = []
        for i, (name, a) in enumerate(zip(v.axle_names, v.axles)):
            row = np.zeros(k.AXLE_FIELDS)
            r0 = a.unsprung_cg_height_m
            for side, sign in zip(range(2), (1.0, -1.0)):
                row[k.A_SPRING_TOP + side] = add(support_point(
                    name, sign * a.half_spring_track_m, a.spring_top_height_m))
                row[k.A_SPRING_BOTTOM + side] = add(axle_point(
                    name, (sign * a.half_spring_track_m, 0.0)))
                row[k.A_DAMPER_TOP + side] = add(support_point(
                    name, sign * a.half_damper_track_m, a.spring_top_height_m))
                row[k.A_DAMPER_BOTTOM + side] = add(axle_point(
                    name, (sign * a.half_damper_track_m, 0.0)))
                row[k.A_TYRE + side] = add(axle_point(name, (sign * a.half_tyre_track_m, -r0)))
            row[k.A_CG] = add(axle_point(name, (0.0, 0.0)))
            h = a.rod_above_unsprung_cg_m
            if a.lateral_location == 'lateral_spring':
                row[k.A_LINK_KIND] = k.LINK_LATERAL_SPRING
                row[k.A_LINK_AXLE] = add(axle_point(name, (0.0, h)))
                row[k.A_LINK_BODY] = add(body_point(a.x_m, 0.0, r0 + h))
                row[k.A_LINK_K] = a.lateral_stiffness_n_per_m
                row[k.A_LINK_C] = a.lateral_damping_n_s_per_m
            else:
                row[k.A_LINK_KIND] = k.LINK_ROD
                e_local, s_ref = rod_joints(a)
                row[k.A_ROD_S] = add(body_point(a.x_m, *s_ref))
                row[k.A_ROD_E] = add(axle_point(name, e_local))
                row[k.A_LINK_AXLE] = row[k.A_LINK_BODY] = -1
            row[[k.A_K, k.A_C, k.A_KT, k.A_CT, k.A_KL, k.A_CL, k.A_MU]] = (
                a.spring_rate_n_per_m, a.damping_n_s_per_m, a.tyre_vertical_stiffness_n_per_m,
                a.tyre_vertical_damping_n_s_per_m, a.tyre_lateral_stiffness_n_per_m,
                a.tyre_lateral_damping_n_s_per_m, a.tyre_friction_coefficient)
            row[[k.A_BUMP_CLEARANCE, k.A_BUMP_STIFFNESS, k.A_REBOUND_CLEARANCE,
                 k.A_REBOUND_STIFFNESS]] = (a.bump_stop_clearance_m, a.bump_stop_stiffness_n_per_m,
                                            a.rebound_stop_clearance_m,
                                            a.rebound_stop_stiffness_n_per_m)
            row[k.A_MASS] = a.unsprung_mass_kg
            row[k.A_X] = a.x_m
            rows.append(row)
        body_cg = add(body_point(xc, yc, zc))
        # The bare chassis's cg (the design load's point), kept for the design statics only.
        self._chassis_cg = add(body_point(0.0, 0.0,
                                          v.body.sprung_cg_height_m))
        frame_rows = np.array([(add_chain(origin), angle) for origin, angle in frames],
                              dtype=float)
        points = np.array(table.rows)
        axles = np.array(rows)
        angles = sorted({int(points[p, k.P_LEVER0 + 4 * j]) for p in range(len(points))
                         for j in range(int(points[p, k.P_LEVERS]))})
        constants = np.zeros(len(k.CONSTANT_NAMES))
        constants[k.G_GRAVITY] = v.body.gravity_m_per_s2
        constants[k.G_BODY_MASS] = self.body.mass_kg
        constants[k.G_BODY_CG] = body_cg
        constants[k.G_PITCH] = pitch
        constants[k.G_PITCH_ARM] = zc - v.body.pitch_centre_height_m
        constants[k.G_N] = n
        constants[k.G_AXLES] = self.n_axles
        masses = [(body_cg, self.body.mass_kg)] + [(int(r[k.A_CG]), r[k.A_MASS]) for r in rows]
        constants[k.G_TOTAL_MASS] = sum(m for _, m in masses)
        constants[k.G_TOTAL_X] = (self.body.mass_kg * xc + sum(
            a.unsprung_mass_kg * a.x_m for a in v.axles)) / constants[k.G_TOTAL_MASS]
        # Rotational inertia on the absolute angles, and every cg whose Jacobian is constant.
        inertia = np.zeros((n, n))
        rotations = [roll] + ([pitch] if pitch >= 0 else [])
        inertia[np.ix_(rotations, rotations)] = self.body.inertia_kg_m2[:len(rotations),
                                                                        :len(rotations)]
        for name, a in zip(v.axle_names, v.axles):
            roll_a = axle_frames[name][1]
            inertia[roll_a, roll_a] += a.unsprung_roll_inertia_kg_m2
        for name, bogie in zip(v.bogie_names, v.bogies):
            inertia[bogie_pitch[name], bogie_pitch[name]] += bogie.beam_pitch_inertia_kg_m2
        variable = []
        for point, mass in masses:
            levers = points[point, k.P_LEVER0:k.P_LEVER0 + 4 * int(points[point, k.P_LEVERS])]
            if np.any(levers.reshape(-1, 4)[:, 2:] != 0.0):
                variable.append((point, mass))
            else:
                jac = self._constant_jacobian(points[point], n)
                inertia += mass * jac.T @ jac
        constant = not variable
        constants[k.G_CONSTANT_MASS] = 1.0 if constant else 0.0
        output_angles = ([roll, pitch] + [axle_frames[name][1] for name in v.axle_names]
                         + [bogie_pitch[b] for b in v.bogie_names])
        self.data = k.Data(points, axles, constants, inertia,
                           # (transposed: the kernel runs through it column by column)
                           np.linalg.inv(inertia).T.copy() if constant else np.zeros((n, n)),
                           np.array(angles, dtype=np.int64),
                           np.array([p for p, _ in variable], dtype=np.int64),
                           np.array([m for _, m in variable], dtype=float),
                           np.array(output_angles, dtype=np.int64), frame_rows,
                           np.array(locals_), k.local_indices(np.array(locals_)))
        self._masses = masses
        self.design_anchors_m = np.zeros(self.n_tyres)
        self._set_preloads()

    @property
    def masses(self):
        """Return every mass as (its cg's point, its mass in kg): the body, then the axles."""
        return list(self._masses)

    def tyre_point(self, axle: int, side: int) -> int:
        """Return the point of an axle's tyre contact (side 0 left, 1 right)."""
        return int(self.data.axles[axle][_kernel().A_TYRE + side])

    @property
    def total_mass_kg(self) -> float:
        """Return the whole vehicle's mass: the body with its payloads and every axle."""
        return float(self.data.constants[_kernel().G_TOTAL_MASS])

    @staticmethod
    def _constant_jacobian(row, n):
        """Return the Jacobian (2 x n) of a point without levers (translations and shears)."""
        k = _kernel()
        jac = np.zeros((2, n))
        if row[k.P_TY] >= 0:
            jac[0, int(row[k.P_TY])] += 1.0
        if row[k.P_TZ] >= 0:
            jac[1, int(row[k.P_TZ])] += 1.0
        for i in range(2):
            if row[k.P_SHEAR_A + 2 * i] >= 0:
                jac[1, int(row[k.P_SHEAR_A + 2 * i])] += row[k.P_SHEAR_A_COEF + 2 * i]
        return jac

    def point(self, x, index: int):
        """Return a point's position (y, z) and Jacobian (2 x n) in state x (or coordinates q)."""
        k = _kernel()
        x = np.asarray(x, float)
        if len(x) == self.n_coordinates:
            x = np.concatenate([x, np.zeros(self.n_coordinates + self.n_tyres)])
        position, jac = np.zeros(2), np.zeros((2, self.n_coordinates))
        k.point_jacobian(self.data, x, index, position, jac)
        return position, jac

    def mass_matrix(self, q) -> np.ndarray:
        """Return M(q): the constant part and every moving cg's m J^T J."""
        m = self.data.inertia.copy()
        for point, mass in zip(self.data.variable_cgs, self.data.cg_masses):
            jac = self.point(q, int(point))[1]
            m += mass * jac.T @ jac
        return m

    # --- the design pose's preloads -------------------------------------------------------------
    def _element_columns(self):
        """
        Return the design pose's element columns W (n x m) and the elements' names.

        A column is the generalised force of a unit element force: springs (+ compression),
        vertical tyres, each axle's lateral tyre force shared by its tyres (+ left on them), each
        lateral spring's force (+ left on the axle).
        """
        k, v = _kernel(), self.vehicle
        q = self.design_coordinates
        columns, names = [], []
        for i, (name, a) in enumerate(zip(v.axle_names, v.axles)):
            row = self.data.axles[i]
            for side in range(2):
                top, jt = self.point(q, int(row[k.A_SPRING_TOP + side]))
                bottom, jb = self.point(q, int(row[k.A_SPRING_BOTTOM + side]))
                axis = (top - bottom) / np.linalg.norm(top - bottom)
                columns.append((jt - jb).T @ axis)
                names.append(f'{name}_spring_{SIDES[side]}')
            for side in range(2):
                columns.append(self.point(q, int(row[k.A_TYRE + side]))[1][1])
                names.append(f'{name}_tyre_{SIDES[side]}')
            columns.append(0.5 * sum(self.point(q, int(row[k.A_TYRE + side]))[1][0]
                                     for side in range(2)))
            names.append(f'{name}_tyre_lateral')
            if row[k.A_LINK_KIND] == k.LINK_LATERAL_SPRING:
                columns.append(self.point(q, int(row[k.A_LINK_AXLE]))[1][0]
                               - self.point(q, int(row[k.A_LINK_BODY]))[1][0])
                names.append(f'{name}_lateral_link')
        return np.array(columns).T, names

    def design_load(self) -> np.ndarray:
        """Return the design load's generalised force: the bare chassis's and axles' weights."""
        k, v = _kernel(), self.vehicle
        q = self.design_coordinates
        g = v.body.gravity_m_per_s2
        load = self.point(q, self._chassis_cg)[1][1] * (-v.body.sprung_mass_kg * g)
        for i, a in enumerate(v.axles):
            load += self.point(q, int(self.data.axles[i][k.A_CG]))[1][1] * (
                -a.unsprung_mass_kg * g)
        return load

    def design_preloads(self) -> dict:
        """
        Return every element's force in the design pose (N), by the linear model's names.

        The linear full vehicle's preloads (its compatible solution of the statically
        indeterminate vehicle), changed by the least amount (in N) that balances the design load
        in the nonlinear geometry (springs on their axes); a determinate vehicle (one axle) has
        exactly one solution, the roll plane's.
        """
        w, names = self._element_columns()
        lin = self.linear
        values = []
        for name in names:
            el = lin.elements[name]
            raw = el.stiffness * (el.q_row @ lin.preload_coordinates)
            values.append(-raw if name.endswith(('_tyre_lateral', '_lateral_link')) else raw)
        f = np.array(values)
        residual = w @ f + self.design_load()
        f = f - np.linalg.lstsq(w, residual, rcond=None)[0]
        balance = np.abs(w @ f + self.design_load()).max()
        scale = self.body.mass_kg * self.vehicle.body.gravity_m_per_s2
        if balance > 1e-9 * scale:
            raise ArithmeticError(f'the design pose cannot be balanced (residual {balance:.3g})')
        return dict(zip(names, f))

    def _set_preloads(self):
        k, v = _kernel(), self.vehicle
        preloads = self.design_preloads()
        self.preloads_n = preloads
        q = self.design_coordinates
        axles = self.data.axles
        for i, (name, a) in enumerate(zip(v.axle_names, v.axles)):
            row = axles[i]
            for side, side_name in enumerate(SIDES):
                top = self.point(q, int(row[k.A_SPRING_TOP + side]))[0]
                bottom = self.point(q, int(row[k.A_SPRING_BOTTOM + side]))[0]
                length = float(np.linalg.norm(top - bottom))
                row[k.A_STATIC + side] = length
                row[k.A_FREE + side] = (length + preloads[f'{name}_spring_{side_name}']
                                        / a.spring_rate_n_per_m)
                row[k.A_TYRE_FREE + side] = (preloads[f'{name}_tyre_{side_name}']
                                             / a.tyre_vertical_stiffness_n_per_m)
                contact = self.point(q, int(row[k.A_TYRE + side]))[0][0]
                self.design_anchors_m[2 * i + side] = contact + (
                    0.5 * preloads[f'{name}_tyre_lateral'] / a.tyre_lateral_stiffness_n_per_m)
            if row[k.A_LINK_KIND] == k.LINK_LATERAL_SPRING:
                row[k.A_LINK_FREE] = (preloads[f'{name}_lateral_link']
                                      / a.lateral_stiffness_n_per_m)

    # --- evaluation -----------------------------------------------------------------------------
    def design_state(self) -> np.ndarray:
        """Return the design pose at rest: [q_design, 0, the anchors there]."""
        return np.concatenate([self.design_coordinates, np.zeros(self.n_coordinates),
                               self.design_anchors_m])

    def full_state(self, x) -> np.ndarray:
        """Return x as a full state (coordinates and rates only: the design anchors added)."""
        x = np.asarray(x, float)
        if len(x) == 2 * self.n_coordinates:
            return np.concatenate([x, self.design_anchors_m])
        if len(x) != self.n_states:
            raise ValueError(f'a state of {len(x)} values (the model has {self.n_states})')
        return x

    def inputs(self, u=None) -> np.ndarray:
        """Return u as a full input vector (None: a level road at rest)."""
        if u is None:
            return np.zeros(self.n_inputs)
        u = np.asarray(u, float)
        if u.shape[-1] != self.n_inputs:
            raise ValueError(f'inputs of {u.shape[-1]} values (the model takes '
                             f'{self.n_inputs}: {", ".join(self.input_names)})')
        return u

    def make_work(self, method: str = 'dop853'):
        """Return fresh work arrays for this vehicle's kernel calls (integrating by `method`)."""
        return _kernel().make_work(self.n_coordinates, self.n_axles, self.n_inputs,
                                   len(self.data.frames), method_code(method))

    # --- the integrator's protocol (physics.nonlinear.NonlinearStepper) -------------------------
    integrator_work = make_work

    @property
    def counter_names(self) -> tuple:
        """Return the integrator's event counters: per wheel lift-offs, landings, time off."""
        wheels = self.vehicle.wheel_names
        return (tuple(f'lift_offs_{w}' for w in wheels) + tuple(f'landings_{w}' for w in wheels)
                + tuple(f'airborne_{w}_s' for w in wheels) + ('switches_unresolved',))

    def step_rows(self, x, u_start, rows, dt_s, foh, mode, counters, work, states) -> int:
        """Take one fixed step per input row (`full_vehicle_kernel.advance`); return the steps."""
        return _kernel().advance(x, u_start, rows, dt_s, foh, mode, self.data, counters, work,
                                 states)

    # --- the reference's protocol (physics.nonlinear.reference_simulate) ------------------------
    @property
    def n_switches(self) -> int:
        """Return the number of switching functions: each tyre's contact, then its slide."""
        return 2 * self.n_tyres

    @property
    def road_columns(self) -> range:
        """Return the inputs' road heights, tyre by tyre."""
        return range(self.n_tyres)

    def switching_functions(self, x, u, slope, mode) -> np.ndarray:
        """Return the switching functions under `mode` (`full_vehicle_kernel.switching`)."""
        g = np.zeros(self.n_switches)
        _kernel().switching(self.full_state(x), self.inputs(u), np.asarray(slope, float),
                            self._modes(mode), self.data, self._work, g)
        return g

    def switch_is_active(self, mode, k) -> bool:
        """Return whether switch k is on under `mode`."""
        return bool(_kernel().switch_active(self._modes(mode), k))

    def switch_mode(self, x, u, mode, k):
        """Switch `mode` across switch k at x (both in place; `full_vehicle_kernel.switch`)."""
        _kernel().switch(x, self.inputs(u), mode, self.data, self._work, k)

    def hold_slides(self, x, u, mode):
        """Hold each sliding tyre's anchor on the friction limit (in place)."""
        _kernel().hold_slides(x, self.inputs(u), mode, self.data, self._work)

    def simulate(self, x0, u, duration_s: float, rtol=1e-11, atol=1e-12, max_step=2.5e-4,
                 t_eval=None, breakpoints_s=()):
        """Integrate from x0 with scipy's DOP853, the switches located: `reference_simulate`."""
        from .nonlinear import reference_simulate
        return reference_simulate(self, x0, u, duration_s, rtol, atol, max_step, t_eval,
                                  breakpoints_s)

    @property
    def system(self) -> 'NonlinearFullVehicleOutputs':
        """Return the labelled outputs (the linear full vehicle's names, and the contacts)."""
        return NonlinearFullVehicleOutputs(self)

    def _modes(self, mode):
        k = _kernel()
        if mode is None:
            return np.full(self.n_tyres, k.BY_STATE, dtype=np.int64)
        return np.asarray(mode, np.int64)

    def on_tilt_table(self, tilt_rad: float) -> 'NonlinearFullVehicleModel':
        """
        Return this vehicle on a platform tilted by tilt_rad (+: its left side up).

        Gravity's component into the platform, g cos(tilt), loads the masses; its component along
        it, g sin(tilt), is the lateral acceleration input the caller gives. The springs' and
        tyres' free lengths stay the vehicle's own.
        """
        k = _kernel()
        tilted = copy.copy(self)
        constants = self.data.constants.copy()
        constants[k.G_GRAVITY] = self.vehicle.gravity_m_per_s2 * math.cos(tilt_rad)
        tilted.data = self.data._replace(constants=constants)
        return tilted

    def evaluate(self, x, u=None, mode=None, body_force_n=(0.0, 0.0)):
        """Return (q'', the forces (axles x FORCE_FIELDS), Q) in state x under inputs u."""
        work = self._work
        _kernel().evaluate(self.full_state(x), self.inputs(u), self._modes(mode), self.data,
                           float(body_force_n[0]), float(body_force_n[1]), work)
        return work.acc.copy(), work.forces.copy(), work.gen.copy()

    def derivative(self, x, u=None, mode=None) -> np.ndarray:
        """Return x' = [q', q'', the anchors' rates]."""
        k = _kernel()
        x = self.full_state(x)
        acc, forces, _ = self.evaluate(x, u, mode)
        anchors = forces[:, k.F_ANCHOR_RATE:k.F_ANCHOR_RATE + 2].reshape(-1)
        return np.concatenate([x[self.n_coordinates:2 * self.n_coordinates], acc, anchors])

    def tyre_loads(self, x, u=None, mode=None) -> np.ndarray:
        """Return every tyre's vertical force (N, wheel by wheel as `wheel_names`)."""
        k = _kernel()
        forces = self.evaluate(x, u, mode)[1]
        return forces[:, k.F_TYRE_VERTICAL:k.F_TYRE_VERTICAL + 2].reshape(-1)

    def modes(self, x, u=None) -> np.ndarray:
        """Return each tyre's mode in x under u: sticking on the road (1) or off it (0)."""
        k = _kernel()
        forces = self.evaluate(x, u)[1]
        return (forces[:, k.F_SWITCH:k.F_SWITCH + 2].reshape(-1) > 0.0).astype(np.int64)

    # --- energy ---------------------------------------------------------------------------------
    def energy(self, x, u=None) -> float:
        """Return the kinetic, elastic and gravitational energy of x (J), on the road of u."""
        k, v = _kernel(), self.vehicle
        x, u = self.full_state(x), self.inputs(u)
        n = self.n_coordinates
        q, qd, anchors = x[:n], x[n:2 * n], x[2 * n:]
        energy = 0.5 * qd @ self.mass_matrix(q) @ qd
        g = self.data.constants[k.G_GRAVITY]
        for point, mass in self._masses:
            energy += mass * g * self.point(q, point)[0][1]
        for i, a in enumerate(v.axles):
            row = self.data.axles[i]
            for side in range(2):
                top = self.point(q, int(row[k.A_SPRING_TOP + side]))[0]
                bottom = self.point(q, int(row[k.A_SPRING_BOTTOM + side]))[0]
                length = float(np.linalg.norm(top - bottom))
                energy += 0.5 * a.spring_rate_n_per_m * (row[k.A_FREE + side] - length) ** 2
                compression = row[k.A_STATIC + side] - length
                for stiffness, beyond in (
                        (a.bump_stop_stiffness_n_per_m, compression - a.bump_stop_clearance_m),
                        (a.rebound_stop_stiffness_n_per_m,
                         -compression - a.rebound_stop_clearance_m)):
                    if beyond > 0.0:
                        energy += 0.5 * stiffness * beyond ** 2
                contact = self.point(q, int(row[k.A_TYRE + side]))[0]
                c = u[2 * i + side] - contact[1] + row[k.A_TYRE_FREE + side]
                if c > 0.0:
                    energy += 0.5 * a.tyre_vertical_stiffness_n_per_m * c ** 2
                energy += 0.5 * a.tyre_lateral_stiffness_n_per_m * (
                    contact[0] - anchors[2 * i + side]) ** 2
            if row[k.A_LINK_KIND] == k.LINK_LATERAL_SPRING:
                dy = (self.point(q, int(row[k.A_LINK_AXLE]))[0][0]
                      - self.point(q, int(row[k.A_LINK_BODY]))[0][0])
                energy += 0.5 * a.lateral_stiffness_n_per_m * (dy - row[k.A_LINK_FREE]) ** 2
        return float(energy)

    # --- equilibria -----------------------------------------------------------------------------
    def static_coordinates(self, u=None, body_force_n=(0.0, 0.0), guess=None,
                           anchors=None, held=None, tolerance=1e-10) -> np.ndarray:
        """
        Return q at rest under constant inputs u (and a force at the body's cg).

        The anchors stay where they are given (default: the design pose's). `held` fixes the
        first rod-located axle's (y, z, roll) and solves for the rest, as the kinetostatic model
        holds its axle. Newton iteration (scipy's hybr) on Q(q) = 0, restarted from where it
        stops; ArithmeticError if the residual does not fall below `tolerance` times the
        vehicle's weight.
        """
        from scipy.optimize import root

        n = self.n_coordinates
        u = self.inputs(u)
        anchors = self.design_anchors_m if anchors is None else np.asarray(anchors, float)
        q0 = self.design_coordinates.copy() if guess is None else np.array(guess, float)
        free = list(range(n))
        if held is not None:
            if self.base_axle is None:
                raise ValueError('held: the vehicle has no rod-located axle to hold')
            q0[:3] = held
            free = free[3:]
        scale = self.total_mass_kg * self.vehicle.gravity_m_per_s2

        def residual(z):
            q = q0.copy()
            q[free] = z
            x = np.concatenate([q, np.zeros(n), anchors])
            return self.evaluate(x, u, body_force_n=body_force_n)[2][free] / scale

        z = q0[free]
        for _ in range(3):
            solution = root(residual, z, method='hybr', tol=tolerance * 1e-2)
            z = solution.x
            if np.max(np.abs(residual(z))) <= tolerance:
                q0[free] = z
                return q0
        raise ArithmeticError(f'full-vehicle static equilibrium not found: {solution.message}')

    def static_state(self, u=None) -> np.ndarray:
        """Return the rest state [q, 0, the design anchors] under constant inputs u."""
        return np.concatenate([self.static_coordinates(u), np.zeros(self.n_coordinates),
                               self.design_anchors_m])

    def linearised(self, x0, u0, step=1e-7):
        """Return (A, B): central-difference Jacobians of x' = f(x, u) at (x0, u0)."""
        x0, u0 = self.full_state(x0), self.inputs(u0)
        a = np.empty((self.n_states, self.n_states))
        b = np.empty((self.n_states, self.n_inputs))
        for i in range(self.n_states):
            dx = np.zeros(self.n_states)
            dx[i] = step
            a[:, i] = (self.derivative(x0 + dx, u0) - self.derivative(x0 - dx, u0)) / (2 * step)
        for i in range(self.n_inputs):
            du = np.zeros(self.n_inputs)
            du[i] = step
            b[:, i] = (self.derivative(x0, u0 + du) - self.derivative(x0, u0 - du)) / (2 * step)
        return a, b


def output_names(model: NonlinearFullVehicleModel) -> tuple:
    """
    Return the outputs' names, in `full_vehicle_kernel.outputs`' order.

    The linear full vehicle's (`physics.full_vehicle.FullVehicleModel.output_maps`): each body's
    positions (road frame), rates and accelerations (a_y added to the lateral ones), each
    axle's forces (+ compression; `_tyre_lateral` the road's on its tyres, + left;
    `_panhard_rod` its tension or `_lateral_link` its force on the axle, + left), then each
    wheel's `<wheel>_in_contact`.
    """
    v = model.vehicle

    def translations(body):
        axes = ('y_m', 'vy_m_per_s', 'ay_m_per_s2', 'z_m', 'vz_m_per_s', 'az_m_per_s2')
        return tuple(f'{body}_{name}' for name in axes)

    def angle(body, axis):
        return (f'{body}_{axis}_rad', f'{body}_v{axis}_rate_rad_per_s',
                f'{body}_a{axis}_rad_per_s2')

    names = translations('sprung') + angle('sprung', 'roll')
    if model.has_pitch:
        names += angle('sprung', 'pitch')
    for axle in v.axle_names:
        names += translations(axle) + angle(axle, 'roll')
    for bogie in v.bogie_names:
        names += angle(bogie, 'pitch')
    for axle, a in zip(v.axle_names, v.axles):
        link = 'panhard_rod' if a.lateral_location == 'panhard_rod' else 'lateral_link'
        names += tuple(f'{axle}_{force}' for force in (
            'spring_left', 'damper_left', 'tyre_left', 'spring_right', 'damper_right',
            'tyre_right', 'tyre_lateral', link))
    return names + tuple(f'{w}_in_contact' for w in v.wheel_names)


class NonlinearFullVehicleOutputs:
    """
    The nonlinear full vehicle's outputs by name, as a LinearSystem gives the linear ones.

    `output(x, u, outputs)` for rows (the tyres' modes from the states), `output_of(x, u, mode)`
    for one state in known modes (a stepper's).
    """

    def __init__(self, model: NonlinearFullVehicleModel):
        self.model = model
        self.output_names = output_names(model)
        self.state_names = model.state_names
        self._work = model.make_work()

    def index(self, name: str) -> int:
        """Return an output's position in `output_names`."""
        return self.output_names.index(name)

    def output_of(self, x, u, mode=None) -> np.ndarray:
        """Return the outputs of one state and input, the tyres in `mode` (None: by x)."""
        m = self.model
        y = np.empty(len(self.output_names))
        _kernel().outputs(m.full_state(x), m.inputs(u), m._modes(mode), m.data, self._work, y)
        return y

    def output(self, x, u, outputs=None) -> np.ndarray:
        """Return the outputs (all, or the named ones in that order) of rows of x and u."""
        m = self.model
        x = np.atleast_2d(np.asarray(x, float))
        u = np.atleast_2d(m.inputs(u))
        y = np.empty((len(x), len(self.output_names)))
        _kernel().outputs_of_rows(x, u, m.data, self._work, y)
        if outputs is not None:
            y = y[:, [self.index(name) for name in outputs]]
        return y


@lru_cache(maxsize=None)
def compile_integrator() -> None:
    """
    Compile (or load from numba's cache) the kernel's integrator and outputs, once a process.

    One compilation serves every vehicle (its data are arrays of the same types); sim_node
    calls this while it builds the model, before it subscribes, as it does the roll plane's.
    """
    from .parameters import VehicleParameters
    model = NonlinearFullVehicleModel(FullVehicleParameters.from_roll_plane(VehicleParameters()))
    x = model.design_state()
    u = np.zeros(model.n_inputs)
    mode = model.modes(x, u)
    model.step_rows(x, u, np.zeros((0, model.n_inputs)), 1e-3, True, mode,
                    np.zeros(len(model.counter_names)), model.make_work(),
                    np.zeros((0, model.n_states)))
    model.system.output_of(x, u, mode)
    model.system.output(x[None], u[None])
