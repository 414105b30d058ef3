"""
The nonlinear full vehicle's equations of motion and its fixed-step integrator, compiled.

`physics.full_vehicle_nonlinear` describes a vehicle to these functions as data (`Data`): every
point the elements act at as a chain of rigid levers, each turned by one angle coordinate, plus
translation coordinates and the body's (and a bogie beam's) pitch, which enters linearly as a
vertical shear (-(x - x_ref) pitch); every mass's cg is such a point. A point's velocity, its
Jacobian column per coordinate and its acceleration's velocity-quadratic part follow from the
levers alone (a lever R(c q_a) r: column c perp(R r), quadratic part -q_a'^2 R r), so one set of
functions serves any number of axles, with or without rods.

Each tyre has a mode as in `physics.nonlinear_kernel` (OFF, STICK, SLIP_POS, SLIP_NEG, SATURATED),
its vertical force k_t c + c_t c' on the road and zero off it, its lateral force the spring k_l to
its anchor with the damper c_l, limited to mu k_t c (the same laws, the same switching functions:
switch t is tyre t's contact, switch n_tyres + t its slide). The integrator is the roll plane's:
a fixed step by DOP853's 8th-order solution or the classical RK4 (Work.method), the modes kept
through a step and every sign change located (Illinois regula falsi: on the step length, or
RK4's on its cubic Hermite interpolant) and switched at.

Numba compiles these with `nonlinear_kernel`'s flags (no reassociation: a fresh compile and the
cache agree to the bit; no runtime: no reference counting in the hot loop).
"""

from collections import namedtuple
import math

import numpy as np

from .nonlinear_kernel import (
    _inline, _jit, _jit_allocating, BY_STATE, DENSE_ROW, DOP853_METHOD, hermite,
    MAX_SWITCHES_PER_STEP, N_STAGES, OFF, RK4_A, RK4_B, RK4_C, RK4_METHOD, RK_A, RK_B, RK_C,
    ROOT_TOLERANCE_S, SATURATED, SLIP_NEG, SLIP_POS, STICK,
)

# A point's row in Data.points: its constant part, translation coordinates (-1: none), two
# linear (shear) terms on z, and up to MAX_LEVERS levers (coordinate, sign, lever y, lever z).
MAX_LEVERS = 5
(P_Y, P_Z, P_TY, P_TZ, P_SHEAR_A, P_SHEAR_A_COEF, P_SHEAR_B, P_SHEAR_B_COEF, P_LEVERS,
 P_LEVER0) = range(10)
POINT_FIELDS = P_LEVER0 + 4 * MAX_LEVERS

# An axle's row in Data.axles: its elements' constants and its points' indices.
AXLE_FIELD_NAMES = (
    'spring_rate', 'damping', 'tyre_stiffness', 'tyre_damping', 'tyre_lateral_stiffness',
    'tyre_lateral_damping', 'tyre_friction',
    'spring_free_length_left', 'spring_free_length_right',
    'spring_static_length_left', 'spring_static_length_right',
    'bump_stop_clearance', 'bump_stop_stiffness', 'rebound_stop_clearance',
    'rebound_stop_stiffness',
    'tyre_free_compression_left', 'tyre_free_compression_right',
    'link_kind', 'link_stiffness', 'link_damping', 'link_free_offset',
    'spring_top_left', 'spring_top_right', 'spring_bottom_left', 'spring_bottom_right',
    'damper_top_left', 'damper_top_right', 'damper_bottom_left', 'damper_bottom_right',
    'tyre_left', 'tyre_right', 'link_axle_point', 'link_body_point', 'cg_point', 'mass',
    'x', 'rod_joint_s', 'rod_joint_e',
)
(A_K, A_C, A_KT, A_CT, A_KL, A_CL, A_MU, A_FREE, _, A_STATIC, _, A_BUMP_CLEARANCE,
 A_BUMP_STIFFNESS, A_REBOUND_CLEARANCE, A_REBOUND_STIFFNESS, A_TYRE_FREE, _, A_LINK_KIND,
 A_LINK_K, A_LINK_C, A_LINK_FREE, A_SPRING_TOP, _, A_SPRING_BOTTOM, _, A_DAMPER_TOP, _,
 A_DAMPER_BOTTOM, _, A_TYRE, _, A_LINK_AXLE, A_LINK_BODY, A_CG, A_MASS, A_X, A_ROD_S,
 A_ROD_E) = range(len(AXLE_FIELD_NAMES))
AXLE_FIELDS = len(AXLE_FIELD_NAMES)
LINK_ROD, LINK_LATERAL_SPRING = 0.0, 1.0

# Global constants (Data.constants).
CONSTANT_NAMES = ('gravity', 'body_mass', 'body_cg_point', 'pitch_coordinate',
                  'pitch_moment_arm', 'n_coordinates', 'n_axles', 'constant_mass',
                  'total_mass', 'total_cg_x')
(G_GRAVITY, G_BODY_MASS, G_BODY_CG, G_PITCH, G_PITCH_ARM, G_N, G_AXLES, G_CONSTANT_MASS,
 G_TOTAL_MASS, G_TOTAL_X) = range(len(CONSTANT_NAMES))

# Each axle's forces (rows of `forces`): springs, dampers and tyres + in compression; the
# road's lateral force on each tyre (+ left); its lateral link's force on the axle (+ left) or
# its rod's tension.
FORCE_FIELDS = ('spring_left', 'spring_right', 'damper_left', 'damper_right',
                'tyre_vertical_left', 'tyre_vertical_right', 'tyre_lateral_left',
                'tyre_lateral_right', 'in_contact_left', 'in_contact_right', 'switch_left',
                'switch_right', 'anchor_rate_left', 'anchor_rate_right', 'link',
                'on_axle_y', 'on_axle_z')
(F_SPRING, _, F_DAMPER, _, F_TYRE_VERTICAL, _, F_TYRE_LATERAL, _, F_CONTACT, _, F_SWITCH, _,
 F_ANCHOR_RATE, _, F_LINK, F_ON_AXLE_Y, F_ON_AXLE_Z) = range(len(FORCE_FIELDS))
N_FORCES = len(FORCE_FIELDS)

# The event counters per tyre (each a block of n_tyres), then the unresolved switches.
COUNTER_BLOCKS = ('lift_offs', 'landings', 'airborne_s')
C_LIFT_OFFS, C_LANDINGS, C_AIRBORNE = range(3)

# The frames (Data.frames): the body and each axle, each an origin (a point's row, a chain) and
# the angle coordinate that turns it. A point of an element is also a lever on its frame
# (Data.locals, parallel to Data.points: its frame, -1 for none; its lever from the origin,
# unrotated; two shears): `evaluate` takes every element's point from its frame's origin and
# gathers the forces on a frame into one force and moment at its origin, so each point costs a
# rotation, and each frame's chain is walked once.
F_ORIGIN, F_ANGLE = range(2)
(L_FRAME, L_Y, L_Z, L_SHEAR_A, L_SHEAR_A_COEF, L_SHEAR_B, L_SHEAR_B_COEF) = range(7)
LOCAL_FIELDS = 7
# A frame's state in Work.frame_state: origin, its velocity, cos and sin of its angle, its rate.
(S_Y, S_Z, S_VY, S_VZ, S_COS, S_SIN, S_RATE) = range(7)

Data = namedtuple('Data', 'points axles constants inertia inverse_mass angles variable_cgs '
                  'cg_masses output_angles frames locals local_indices')
# A frame point's integer fields (Data.local_indices, parallel to Data.locals): its frame and its
# two shears' coordinates (-1: none), read in the hot loop without a conversion from float.
LOCAL_INDEX_FIELDS = (L_FRAME, L_SHEAR_A, L_SHEAR_B)


def local_indices(locals_) -> np.ndarray:
    """Return Data.local_indices of a Data.locals table."""
    return np.ascontiguousarray(locals_[:, list(LOCAL_INDEX_FIELDS)].astype(np.int64))


Work = namedtuple('Work', 'stages x u forces acc gen trial end g u_previous g_start g_end slope '
                  'cosines sines mass jy jz by_state frame_state frame_wrench method')


def make_work(n_coordinates: int, n_axles: int, n_inputs: int, n_frames: int,
              method: int = DOP853_METHOD) -> Work:
    """Allocate the work arrays of one integration of a vehicle of this size by `method`."""
    n_states = 2 * n_coordinates + 2 * n_axles
    n_switches = 4 * n_axles
    return Work(np.zeros((N_STAGES, n_states)), np.zeros(n_states), np.zeros(n_inputs),
                np.zeros((n_axles, N_FORCES)), np.zeros(n_coordinates), np.zeros(n_coordinates),
                np.zeros(n_states), np.zeros(n_states), np.zeros(n_switches),
                np.zeros(n_inputs), np.zeros(n_switches), np.zeros(n_switches),
                np.zeros(2 * n_axles), np.ones(n_coordinates), np.zeros(n_coordinates),
                np.zeros((n_coordinates, n_coordinates)), np.zeros(n_coordinates),
                np.zeros(n_coordinates), np.full(2 * n_axles, BY_STATE, dtype=np.int64),
                np.zeros((n_frames, 7)), np.zeros((n_frames, 3)),
                np.array([method], dtype=np.int64))


@_inline
def _trig(x, data, cosines, sines):
    """Fill the cosines and sines of the angle coordinates (the others keep 1 and 0)."""
    for i in range(data.angles.shape[0]):
        a = data.angles[i]
        cosines[a] = math.cos(x[a])
        sines[a] = math.sin(x[a])


@_inline
def _lever(row, k, cosines, sines):
    """Return lever k of a point: its coordinate, its sign and the lever R(c q_a) r (y, z)."""
    base = P_LEVER0 + 4 * k
    a = int(row[base])
    c = row[base + 1]
    co, si = cosines[a], c * sines[a]
    return (a, c, co * row[base + 2] - si * row[base + 3],
            si * row[base + 2] + co * row[base + 3])


@_inline
def _shears(row, first, x, n):
    """Return a row's two shears' (z, vz): coefficient times coordinate, and rate, from `first`."""
    dz = dvz = 0.0
    for k in range(2):
        a = int(row[first + 2 * k])
        if a >= 0:
            coef = row[first + 2 * k + 1]
            dz += coef * x[a]
            dvz += coef * x[n + a]
    return dz, dvz


@_inline
def _point(row, x, n, cosines, sines):
    """
    Return a point's (y, z, vy, vz, gy, gz): position, velocity, acceleration's quadratic part.

    The acceleration is J q'' + (gy, gz).
    """
    py, pz = row[P_Y], row[P_Z]
    vy = vz = gy = gz = 0.0
    ty, tz = int(row[P_TY]), int(row[P_TZ])
    if ty >= 0:
        py += x[ty]
        vy += x[n + ty]
    if tz >= 0:
        pz += x[tz]
        vz += x[n + tz]
    dz, dvz = _shears(row, P_SHEAR_A, x, n)
    pz += dz
    vz += dvz
    for k in range(int(row[P_LEVERS])):
        a, c, ly, lz = _lever(row, k, cosines, sines)
        w = c * x[n + a]
        py += ly
        pz += lz
        vy -= w * lz
        vz += w * ly
        gy -= w * w * ly
        gz -= w * w * lz
    return py, pz, vy, vz, gy, gz


@_inline
def _apply(row, cosines, sines, fy, fz, gen):
    """Add a force (fy, fz) at a point to the generalised forces: gen += J^T f."""
    ty, tz = int(row[P_TY]), int(row[P_TZ])
    if ty >= 0:
        gen[ty] += fy
    if tz >= 0:
        gen[tz] += fz
    for k in range(2):
        a = int(row[P_SHEAR_A + 2 * k])
        if a >= 0:
            gen[a] += row[P_SHEAR_A_COEF + 2 * k] * fz
    for k in range(int(row[P_LEVERS])):
        a, c, ly, lz = _lever(row, k, cosines, sines)
        gen[a] += c * (ly * fz - lz * fy)


@_inline
def _jacobian(row, cosines, sines, jy, jz):
    """Fill a point's Jacobian rows jy, jz (zeroed first)."""
    for i in range(jy.shape[0]):
        jy[i] = 0.0
        jz[i] = 0.0
    ty, tz = int(row[P_TY]), int(row[P_TZ])
    if ty >= 0:
        jy[ty] += 1.0
    if tz >= 0:
        jz[tz] += 1.0
    for k in range(2):
        a = int(row[P_SHEAR_A + 2 * k])
        if a >= 0:
            jz[a] += row[P_SHEAR_A_COEF + 2 * k]
    for k in range(int(row[P_LEVERS])):
        a, c, ly, lz = _lever(row, k, cosines, sines)
        jy[a] -= c * lz
        jz[a] += c * ly


@_jit_allocating
def point_jacobian(data, x, index, position, jacobian):
    """Fill a point's position (2) and Jacobian (2 x n) at state x (statics, tests)."""
    n = int(data.constants[G_N])
    cosines, sines = np.ones(n), np.zeros(n)
    _trig(x, data, cosines, sines)
    row = data.points[index]
    py, pz, _, _, _, _ = _point(row, x, n, cosines, sines)
    position[0], position[1] = py, pz
    _jacobian(row, cosines, sines, jacobian[0], jacobian[1])


@_inline
def _frames(x, data, n, cosines, sines, state, wrench):
    """Fill each frame's state (origin, velocity, cos, sin, rate) and clear its wrench."""
    for f in range(data.frames.shape[0]):
        py, pz, vy, vz, _, _ = _point(data.points[int(data.frames[f, F_ORIGIN])], x, n,
                                      cosines, sines)
        a = int(data.frames[f, F_ANGLE])
        state[f, S_Y], state[f, S_Z], state[f, S_VY], state[f, S_VZ] = py, pz, vy, vz
        state[f, S_COS], state[f, S_SIN], state[f, S_RATE] = cosines[a], sines[a], x[n + a]
        wrench[f, 0] = wrench[f, 1] = wrench[f, 2] = 0.0


@_inline
def _local_shears(row, indices, x, n):
    """Return a frame point's two shears' (z, vz) (`_shears` with its integer fields)."""
    dz = dvz = 0.0
    for k in range(2):
        a = indices[1 + k]
        if a >= 0:
            coef = row[L_SHEAR_A_COEF + 2 * k]
            dz += coef * x[a]
            dvz += coef * x[n + a]
    return dz, dvz


@_inline
def _local(row, indices, x, n, state):
    """Return a frame point's (y, z, vy, vz, lever y, lever z), its lever turned."""
    f = indices[0]
    co, si = state[f, S_COS], state[f, S_SIN]
    ly = co * row[L_Y] - si * row[L_Z]
    lz = si * row[L_Y] + co * row[L_Z]
    w = state[f, S_RATE]
    py, pz = state[f, S_Y] + ly, state[f, S_Z] + lz
    vy, vz = state[f, S_VY] - w * lz, state[f, S_VZ] + w * ly
    dz, dvz = _local_shears(row, indices, x, n)
    return py, pz + dz, vy, vz + dvz, ly, lz


@_inline
def _apply_local(row, indices, ly, lz, fy, fz, wrench, gen):
    """Add a force at a frame point to its frame's wrench (and its shears' forces to gen)."""
    f = indices[0]
    wrench[f, 0] += fy
    wrench[f, 1] += fz
    wrench[f, 2] += ly * fz - lz * fy
    for k in range(2):
        a = indices[1 + k]
        if a >= 0:
            gen[a] += row[L_SHEAR_A_COEF + 2 * k] * fz


@_inline
def _axis(a, top_field, bottom_field, locals_, indices, x, n, state):
    """
    Return an element's (length, unit vector y, z, extension rate, its ends' levers) on an axle.

    The element runs from its top point (a[top_field]) down to its bottom (a[bottom_field]).
    """
    top, bottom = int(a[top_field]), int(a[bottom_field])
    ty, tz, tvy, tvz, tly, tlz = _local(locals_[top], indices[top], x, n, state)
    by, bz, bvy, bvz, bly, blz = _local(locals_[bottom], indices[bottom], x, n, state)
    dy, dz = ty - by, tz - bz
    distance = math.sqrt(dy * dy + dz * dz)
    inverse = 1.0 / distance
    ey, ez = dy * inverse, dz * inverse
    return distance, ey, ez, ey * (tvy - bvy) + ez * (tvz - bvz), tly, tlz, bly, blz


@_inline
def _apply_axis(a, top_field, bottom_field, axis, f, locals_, indices, wrench, gen, on_y, on_z):
    """Apply an element's force f (+ pushing its ends apart) at its ends; return the axle's sum."""
    _, ey, ez, _, tly, tlz, bly, blz = axis
    top, bottom = int(a[top_field]), int(a[bottom_field])
    _apply_local(locals_[top], indices[top], tly, tlz, f * ey, f * ez, wrench, gen)
    _apply_local(locals_[bottom], indices[bottom], bly, blz, -f * ey, -f * ez, wrench, gen)
    return on_y - f * ey, on_z - f * ez


@_inline
def _apply_frames(data, cosines, sines, wrench, gen):
    """Add each frame's gathered force at its origin and its moment on its angle to gen."""
    for f in range(data.frames.shape[0]):
        _apply(data.points[int(data.frames[f, F_ORIGIN])], cosines, sines, wrench[f, 0],
               wrench[f, 1], gen)
        gen[int(data.frames[f, F_ANGLE])] += wrench[f, 2]


@_inline
def _spring_force(length, side, a):
    """Return a spring's force at `length` (N, + compression) with its stops (the roll plane's)."""
    compression = a[A_STATIC + side] - length
    force = a[A_K] * (a[A_FREE + side] - length)
    bump = compression - a[A_BUMP_CLEARANCE]
    if bump > 0.0:
        force += a[A_BUMP_STIFFNESS] * bump
    rebound = -compression - a[A_REBOUND_CLEARANCE]
    if rebound > 0.0:
        force -= a[A_REBOUND_STIFFNESS] * rebound
    return force


@_inline
def _tyre(x, u, data, axle, side, n, n_tyres, cosines, sines):
    """
    Return a tyre's (y, vy, vz, compression, F, g) and its contact point's row.

    F = k_t c + c_t c' is the vertical force it would press with; g = min(k_t c, F).
    """
    a = data.axles[axle]
    row = data.points[int(a[A_TYRE + side])]
    py, pz, vy, vz, _, _ = _point(row, x, n, cosines, sines)
    compression, vertical, g = _tyre_law(a, u, 2 * axle + side, side, n_tyres, pz, vz)
    return py, vy, vz, compression, vertical, g


@_inline
def _tyre_law(a, u, t, side, n_tyres, pz, vz):
    """Return tyre t's (compression c, F = k_t c + c_t c', g = min(k_t c, F)) at its contact."""
    compression = u[t] - pz + a[A_TYRE_FREE + side]
    vertical = a[A_KT] * compression + a[A_CT] * (u[n_tyres + t] - vz)
    return compression, vertical, min(a[A_KT] * compression, vertical)


@_inline
def _friction_limit(a, compression):
    return a[A_MU] * a[A_KT] * max(compression, 0.0)


@_inline
def _on_road(mode_t, g):
    return mode_t >= STICK or (mode_t == BY_STATE and g > 0.0)


@_inline
def _slide_sign(mode_t):
    return 1.0 if mode_t == SLIP_POS else -1.0


@_inline
def _sliding(mode_t):
    return mode_t == SLIP_POS or mode_t == SLIP_NEG


@_inline
def _pull(x, a, anchor_index, py, vy):
    """Return a tyre's spring and damper force towards its anchor (N, + pulling it -y)."""
    return a[A_KL] * (py - x[anchor_index]) + a[A_CL] * vy


@_inline
def _lateral(x, a, anchor_index, mode_t, py, vy, compression):
    """Return a tyre on the road's lateral force and its anchor's rate (the roll plane's law)."""
    spring = -_pull(x, a, anchor_index, py, vy)
    if a[A_MU] <= 0.0 or mode_t == STICK:
        return spring, 0.0
    limit = _friction_limit(a, compression)
    if _sliding(mode_t):
        return -_slide_sign(mode_t) * limit, vy
    return max(-limit, min(limit, spring)), 0.0


@_inline
def _cholesky_solve(m, b, n):
    """Solve m z = b in place (b becomes z) by Cholesky; m is overwritten by its factor."""
    for j in range(n):
        d = m[j, j]
        for k in range(j):
            d -= m[j, k] * m[j, k]
        d = math.sqrt(d)
        m[j, j] = d
        inverse = 1.0 / d
        for i in range(j + 1, n):
            s = m[i, j]
            for k in range(j):
                s -= m[i, k] * m[j, k]
            m[i, j] = s * inverse
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= m[i, k] * b[k]
        b[i] = s / m[i, i]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for k in range(i + 1, n):
            s -= m[k, i] * b[k]
        b[i] = s / m[i, i]


def _evaluate(x, u, mode, data, extra_y, extra_z, work):
    """
    Evaluate the vehicle in state x under inputs u: accelerations, element forces, Q.

    `mode` (one per tyre) imposes each tyre's mode or leaves it to the state (BY_STATE);
    (extra_y, extra_z) is an added force at the body's cg (statics). Fills work.acc (q''),
    work.forces (FORCE_FIELDS per axle) and work.gen (Q less the velocity-quadratic terms).
    """
    const = data.constants
    n = int(const[G_N])
    n_axles = int(const[G_AXLES])
    n_tyres = 2 * n_axles
    cosines, sines, gen, forces, acc = work.cosines, work.sines, work.gen, work.forces, work.acc
    state, wrench = work.frame_state, work.frame_wrench
    _trig(x, data, cosines, sines)
    _frames(x, data, n, cosines, sines, state, wrench)
    locals_, indices = data.locals, data.local_indices
    for i in range(n):
        gen[i] = 0.0
    g = const[G_GRAVITY]
    a_y = u[2 * n_tyres]
    for axle in range(n_axles):
        a = data.axles[axle]
        on_y = on_z = 0.0
        # Springs and dampers along their axes, top on the body (or beam), bottom on the axle.
        for element in range(4):
            side = element % 2
            top_field = (A_SPRING_TOP if element < 2 else A_DAMPER_TOP) + side
            bottom_field = (A_SPRING_BOTTOM if element < 2 else A_DAMPER_BOTTOM) + side
            axis = _axis(a, top_field, bottom_field, locals_, indices, x, n, state)
            if element < 2:
                f = _spring_force(axis[0], side, a)
                forces[axle, F_SPRING + side] = f
            else:
                f = -a[A_C] * axis[3]
                forces[axle, F_DAMPER + side] = f
            on_y, on_z = _apply_axis(a, top_field, bottom_field, axis, f, locals_, indices,
                                     wrench, gen, on_y, on_z)
        # Tyres: unilateral contacts on the road.
        for side in range(2):
            t = 2 * axle + side
            i = int(a[A_TYRE + side])
            row, ix = locals_[i], indices[i]
            py, pz, vy, vz, ly, lz = _local(row, ix, x, n, state)
            compression, vertical, sw = _tyre_law(a, u, t, side, n_tyres, pz, vz)
            forces[axle, F_SWITCH + side] = sw
            anchor = 2 * n + t
            if _on_road(mode[t], sw):
                lateral, anchor_rate = _lateral(x, a, anchor, mode[t], py, vy, compression)
                forces[axle, F_TYRE_VERTICAL + side] = vertical
                forces[axle, F_TYRE_LATERAL + side] = lateral
                forces[axle, F_CONTACT + side] = 1.0
                forces[axle, F_ANCHOR_RATE + side] = anchor_rate
                _apply_local(row, ix, ly, lz, lateral, vertical, wrench, gen)
                on_y += lateral
                on_z += vertical
            else:
                forces[axle, F_TYRE_VERTICAL + side] = 0.0
                forces[axle, F_TYRE_LATERAL + side] = 0.0
                forces[axle, F_CONTACT + side] = 0.0
                forces[axle, F_ANCHOR_RATE + side] = vy
        # A lateral spring and damper between the axle and the body, along y.
        if a[A_LINK_KIND] == LINK_LATERAL_SPRING:
            axle_i, body_i = int(a[A_LINK_AXLE]), int(a[A_LINK_BODY])
            on_axle, on_body = locals_[axle_i], locals_[body_i]
            ay_, _, avy, _, aly, alz = _local(on_axle, indices[axle_i], x, n, state)
            byy, _, bvy_, _, bly_, blz_ = _local(on_body, indices[body_i], x, n, state)
            f = -a[A_LINK_K] * (ay_ - byy - a[A_LINK_FREE]) - a[A_LINK_C] * (avy - bvy_)
            forces[axle, F_LINK] = f
            _apply_local(on_axle, indices[axle_i], aly, alz, f, 0.0, wrench, gen)
            _apply_local(on_body, indices[body_i], bly_, blz_, -f, 0.0, wrench, gen)
            on_y += f
        # The axle's weight and the d'Alembert force of a_y.
        mass = a[A_MASS]
        i = int(a[A_CG])
        _, _, _, _, ly, lz = _local(locals_[i], indices[i], x, n, state)
        _apply_local(locals_[i], indices[i], ly, lz, -mass * a_y, -mass * g, wrench, gen)
        forces[axle, F_ON_AXLE_Y] = on_y - mass * a_y
        forces[axle, F_ON_AXLE_Z] = on_z - mass * g
    body_mass = const[G_BODY_MASS]
    i = int(const[G_BODY_CG])
    _, _, _, _, ly, lz = _local(locals_[i], indices[i], x, n, state)
    _apply_local(locals_[i], indices[i], ly, lz, -body_mass * a_y + extra_y,
                 -body_mass * g + extra_z, wrench, gen)
    _apply_frames(data, cosines, sines, wrench, gen)
    points = data.points
    pitch = int(const[G_PITCH])
    if pitch >= 0:
        gen[pitch] -= body_mass * const[G_PITCH_ARM] * u[2 * n_tyres + 1]
    # M q'' = Q - sum m J^T (quadratic part); M = the constant part + the moving cgs' m J^T J.
    b = acc
    for i in range(n):
        b[i] = gen[i]
    if const[G_CONSTANT_MASS] > 0.0:
        # Column by column: the inner loop has no reduction, so it vectorises without
        # reassociation (which the kernel's flags leave out).
        z = work.jy
        for i in range(n):
            z[i] = 0.0
        for j in range(n):
            bj = b[j]
            for i in range(n):
                z[i] += data.inverse_mass[j, i] * bj   # M^-1 transposed (full_vehicle_nonlinear)
        for i in range(n):
            acc[i] = z[i]
        return
    m = work.mass
    for i in range(n):
        for j in range(n):
            m[i, j] = data.inertia[i, j]
    jy, jz = work.jy, work.jz
    for c in range(data.variable_cgs.shape[0]):
        row = points[data.variable_cgs[c]]
        mass = data.cg_masses[c]
        _, _, _, _, gy, gz = _point(row, x, n, cosines, sines)
        _jacobian(row, cosines, sines, jy, jz)
        for i in range(n):
            wy, wz = mass * jy[i], mass * jz[i]
            if wy == 0.0 and wz == 0.0:
                continue
            b[i] -= wy * gy + wz * gz
            for j in range(n):
                m[i, j] += wy * jy[j] + wz * jz[j]
    _cholesky_solve(m, b, n)


# Called by statics, the outputs and tests; the stages (`_rk_stages`, compiled once for both
# tableaux) take their own copy inlined: no call passing Data's and Work's arrays each stage.
evaluate = _jit(_evaluate)
_evaluate_inline = _inline(_evaluate)


@_inline
def _rates(x, out, row, work):
    """Fill out[row] = x' = [q', q'', the anchors' rates] from an evaluation's results."""
    n = work.acc.shape[0]
    for i in range(n):
        out[row, i] = x[n + i]
        out[row, n + i] = work.acc[i]
    for axle in range(work.forces.shape[0]):
        out[row, 2 * n + 2 * axle] = work.forces[axle, F_ANCHOR_RATE]
        out[row, 2 * n + 2 * axle + 1] = work.forces[axle, F_ANCHOR_RATE + 1]


@_inline
def derivative(x, u, mode, data, out, row, work):
    """Fill out[row] = x' = [q', q'', the anchors' rates]."""
    evaluate(x, u, mode, data, 0.0, 0.0, work)
    _rates(x, out, row, work)


@_inline
def _stage_derivative(x, u, mode, data, out, row, work):
    """Fill out[row] as `derivative` does, the evaluation inlined (the stages')."""
    _evaluate_inline(x, u, mode, data, 0.0, 0.0, work)
    _rates(x, out, row, work)


@_inline
def _inputs_at(u0, u1, fraction, foh, u):
    if foh:
        for i in range(u.shape[0]):
            u[i] = u0[i] + fraction * (u1[i] - u0[i])
    else:
        for i in range(u.shape[0]):
            u[i] = u0[i]


@_jit
def _rk_stages(x, u0, u1, dt, foh, t0, h, mode, data, work, x_out, rk_a, rk_b, rk_c):
    """One explicit Runge-Kutta step of the tableau (rk_a, rk_b, rk_c), its stages in work."""
    k = work.stages
    xs, u = work.x, work.u
    n_states = x.shape[0]
    for s in range(rk_b.shape[0]):
        for i in range(n_states):
            xs[i] = 0.0
        for j in range(s):
            a = rk_a[s, j]
            for i in range(n_states):
                xs[i] += a * k[j, i]
        for i in range(n_states):
            xs[i] = x[i] + h * xs[i]
        _inputs_at(u0, u1, (t0 + rk_c[s] * h) / dt, foh, u)
        _stage_derivative(xs, u, mode, data, k, s, work)
    for i in range(n_states):
        x_out[i] = 0.0
    for s in range(rk_b.shape[0]):
        b = rk_b[s]
        for i in range(n_states):
            x_out[i] += b * k[s, i]
    for i in range(n_states):
        x_out[i] = x[i] + h * x_out[i]


@_jit
def rk_step(x, u0, u1, dt, foh, t0, h, mode, data, work, x_out):
    """One step of length h from x at t0 into a fixed step [0, dt] into x_out (work.method)."""
    if work.method[0] == RK4_METHOD:
        _rk_stages(x, u0, u1, dt, foh, t0, h, mode, data, work, x_out, RK4_A, RK4_B, RK4_C)
    else:
        _rk_stages(x, u0, u1, dt, foh, t0, h, mode, data, work, x_out, RK_A, RK_B, RK_C)


@_jit
def switching(x, u, slope, mode, data, work, g):
    """
    Fill g (4 per axle) with the switching functions under `mode` (the roll plane's).

    g[t] > 0: tyre t presses on the road; g[n_tyres + t] > 0: it slides (-1 where it cannot).
    `slope` (per tyre) is the road's rate as the integration runs it.
    """
    _trig(x, data, work.cosines, work.sines)
    for t in range(mode.shape[0]):
        g[t], g[mode.shape[0] + t] = _tyre_switching(x, u, slope, mode, data, work, t)


@_inline
def _tyre_switching(x, u, slope, mode, data, work, t):
    """Return tyre t's two switching functions (contact, slide), the trig of x in work."""
    n = work.acc.shape[0]
    n_tyres = mode.shape[0]
    axle, side = t // 2, t % 2
    a = data.axles[axle]
    py, vy, vz, compression, _, contact = _tyre(x, u, data, axle, side, n, n_tyres,
                                                work.cosines, work.sines)
    m = mode[t]
    mu = a[A_MU]
    if mu <= 0.0 or m < STICK or m == SATURATED:
        return contact, -1.0
    if m == STICK:
        return contact, abs(_pull(x, a, 2 * n + t, py, vy)) - _friction_limit(a, compression)
    return contact, _slide_sign(m) * vy - mu * a[A_KT] * (slope[t] - vz) / a[A_KL]


@_inline
def _hold_slide(x, u, data, t, s, n, n_tyres, cosines, sines):
    """Put a sliding tyre's anchor where its spring holds the friction force s mu k_t c."""
    axle, side = t // 2, t % 2
    a = data.axles[axle]
    py, vy, _, compression, _, _ = _tyre(x, u, data, axle, side, n, n_tyres, cosines, sines)
    x[2 * n + t] = py - (s * _friction_limit(a, compression) - a[A_CL] * vy) / a[A_KL]


@_jit
def hold_slides(x, u, mode, data, work):
    """Hold each sliding tyre's anchor on the friction limit (in place)."""
    n = work.acc.shape[0]
    n_tyres = mode.shape[0]
    sliding = False
    for t in range(n_tyres):
        sliding = sliding or _sliding(mode[t])
    if not sliding:
        return
    _trig(x, data, work.cosines, work.sines)
    for t in range(n_tyres):
        if _sliding(mode[t]):
            _hold_slide(x, u, data, t, _slide_sign(mode[t]), n, n_tyres, work.cosines,
                        work.sines)


@_jit
def switch(x, u, mode, data, work, k):
    """Switch `mode` across switch k at state x (in place), as the roll plane's `switch`."""
    hold_slides(x, u, mode, data, work)
    n = work.acc.shape[0]
    n_tyres = mode.shape[0]
    cosines, sines = work.cosines, work.sines
    _trig(x, data, cosines, sines)
    t = k % n_tyres
    axle, side = t // 2, t % 2
    a = data.axles[axle]
    py, vy, _, _, _, _ = _tyre(x, u, data, axle, side, n, n_tyres, cosines, sines)
    if k < n_tyres:
        if mode[t] >= STICK:
            mode[t] = OFF
        else:
            mode[t] = STICK
            if a[A_MU] > 0.0:
                x[2 * n + t] = py
    elif mode[t] == STICK:
        pull = _pull(x, a, 2 * n + t, py, vy)
        forward = pull > 0.0 if pull != 0.0 else vy > 0.0
        mode[t] = SLIP_POS if forward else SLIP_NEG
        _hold_slide(x, u, data, t, _slide_sign(mode[t]), n, n_tyres, cosines, sines)
    else:
        mode[t] = STICK


@_inline
def switch_active(mode, k):
    """Return whether switch k is on: tyre k on the road, or tyre k - n_tyres sliding."""
    n_tyres = mode.shape[0]
    if k < n_tyres:
        return mode[k] >= STICK
    return mode[k - n_tyres] == SLIP_POS or mode[k - n_tyres] == SLIP_NEG


@_jit
def _g_after(x, u0, u1, dt, foh, t0, h, mode, data, work, k, dense, step):
    """
    Return switch k's g at h into the step of `step` from x at t0 (its state in work.trial).

    Dense: on the step's interpolant (`hermite`); else after a step of h.
    """
    if dense:
        hermite(x, work, step, h, work.trial)
    else:
        rk_step(x, u0, u1, dt, foh, t0, h, mode, data, work, work.trial)
    _inputs_at(u0, u1, (t0 + h) / dt, foh, work.u)
    _trig(work.trial, data, work.cosines, work.sines)
    n_tyres = mode.shape[0]
    contact, slide = _tyre_switching(work.trial, work.u, work.slope, mode, data, work,
                                     k % n_tyres)
    return contact if k < n_tyres else slide


@_inline
def _count_contact(counters, mode, k, n_tyres):
    """Count tyre k's lift-off or landing as its contact switches."""
    block = C_LIFT_OFFS if mode[k] >= STICK else C_LANDINGS
    counters[block * n_tyres + k] += 1.0


@_inline
def _count_airborne(counters, mode, h, n_tyres):
    for t in range(n_tyres):
        if mode[t] == OFF:
            counters[C_AIRBORNE * n_tyres + t] += h


@_jit
def fixed_step(x, u0, u1, dt, foh, mode, data, counters, work):
    """
    Advance x (in place) by one fixed step dt, switching modes where a g changes sign.

    The roll plane's `nonlinear_kernel.fixed_step` for any number of tyres; `counters` holds
    per tyre its lift-offs, landings and time off the road (COUNTER_BLOCKS), then the switches
    left unresolved.
    """
    n_tyres = mode.shape[0]
    n_switches = 2 * n_tyres
    unresolved = 3 * n_tyres
    dense = work.method[0] == RK4_METHOD
    t = 0.0
    switches = 0
    g_start, g_end = work.g_start, work.g_end
    for tyre in range(n_tyres):
        work.slope[tyre] = ((u1[tyre] - u0[tyre]) / dt) if foh else 0.0
    _inputs_at(u0, u1, 0.0, foh, work.u)
    hold_slides(x, work.u, mode, data, work)
    switching(x, work.u, work.slope, mode, data, work, g_start)
    for k in range(n_switches):
        if (g_start[k] > 0.0) != switch_active(mode, k):
            if k < n_tyres:
                _count_contact(counters, mode, k, n_tyres)
            switch(x, work.u, mode, data, work, k)
            switches += 1
            switching(x, work.u, work.slope, mode, data, work, g_start)
    while True:
        h = dt - t
        rk_step(x, u0, u1, dt, foh, t, h, mode, data, work, work.end)
        _inputs_at(u0, u1, 1.0, foh, work.u)
        switching(work.end, work.u, work.slope, mode, data, work, g_end)
        disagree = False
        for k in range(n_switches):
            if (g_end[k] > 0.0) != switch_active(mode, k):
                disagree = True
        first_k = -1
        first_time = h
        if disagree and switches < MAX_SWITCHES_PER_STEP:
            if dense:   # the interpolant's last datum: the end's derivative
                derivative(work.end, work.u, mode, data, work.stages, DENSE_ROW, work)
            _inputs_at(u0, u1, t / dt, foh, work.u)
            switching(x, work.u, work.slope, mode, data, work, g_start)
            for k in range(n_switches):
                active = switch_active(mode, k)
                if (g_end[k] > 0.0) == active:
                    continue
                if (g_start[k] > 0.0) != active:
                    root = 0.0
                else:
                    lo, hi, g_lo, g_hi = 0.0, h, g_start[k], g_end[k]
                    root = hi
                    kept = 0
                    for _ in range(100):
                        if hi - lo <= ROOT_TOLERANCE_S:
                            break
                        trial = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
                        if not lo < trial < hi:
                            trial = 0.5 * (lo + hi)
                        g_trial = _g_after(x, u0, u1, dt, foh, t, trial, mode, data, work, k,
                                           dense, h)
                        if (g_trial > 0.0) == (g_lo > 0.0):
                            lo, g_lo = trial, g_trial
                            if kept == 1:
                                g_hi *= 0.5
                            kept = 1
                        else:
                            hi, g_hi = trial, g_trial
                            if kept == -1:
                                g_lo *= 0.5
                            kept = -1
                    root = hi
                if root < first_time or first_k < 0:
                    first_k, first_time = k, root
        elif disagree:
            counters[unresolved] += 1.0
        if first_k < 0:
            _count_airborne(counters, mode, h, n_tyres)
            for i in range(x.shape[0]):
                x[i] = work.end[i]
            _inputs_at(u0, u1, 1.0, foh, work.u)
            hold_slides(x, work.u, mode, data, work)
            return switches
        if first_time > 0.0:
            if dense:
                hermite(x, work, h, first_time, work.trial)
            else:
                rk_step(x, u0, u1, dt, foh, t, first_time, mode, data, work, work.trial)
            for i in range(x.shape[0]):
                x[i] = work.trial[i]
            _count_airborne(counters, mode, first_time, n_tyres)
        t += first_time
        if first_k < n_tyres:
            _count_contact(counters, mode, first_k, n_tyres)
        _inputs_at(u0, u1, t / dt, foh, work.u)
        switch(x, work.u, mode, data, work, first_k)
        switches += 1
        if t >= dt:
            return switches


@_jit
def rolled_over(x, mode, data, work):
    """
    Return whether the vehicle has rolled over: one side's tyres off, the cg beyond the other's.

    One side's tyres are all off the road and the whole vehicle's cg lies beyond the line through
    the other side's first and last contacts (at the cg's station). Past that the weight's
    moment about that line rolls it further under gravity alone.
    """
    n_tyres = mode.shape[0]
    left_on = right_on = False
    for t in range(n_tyres):
        if mode[t] >= STICK:
            if t % 2 == 0:
                left_on = True
            else:
                right_on = True
    if left_on == right_on:
        return False
    loaded = 1 if right_on else 0
    const = data.constants
    n = int(const[G_N])
    cosines, sines = work.cosines, work.sines
    _trig(x, data, cosines, sines)
    points = data.points
    total = const[G_BODY_MASS]
    cg_y = total * _point(points[int(const[G_BODY_CG])], x, n, cosines, sines)[0]
    first = last = -1
    for axle in range(int(const[G_AXLES])):
        a = data.axles[axle]
        cg_y += a[A_MASS] * _point(points[int(a[A_CG])], x, n, cosines, sines)[0]
        total += a[A_MASS]
        if mode[2 * axle + loaded] >= STICK:
            if first < 0:
                first = axle
            last = axle
    cg_y /= total
    y_first = _point(points[int(data.axles[first][A_TYRE + loaded])], x, n, cosines, sines)[0]
    y_last = _point(points[int(data.axles[last][A_TYRE + loaded])], x, n, cosines, sines)[0]
    x_first, x_last = data.axles[first][A_X], data.axles[last][A_X]
    if first == last or x_first == x_last:
        edge = y_first
    else:
        edge = y_first + (y_last - y_first) * (const[G_TOTAL_X] - x_first) / (x_last - x_first)
    return cg_y < edge if loaded == 1 else cg_y > edge


@_jit
def advance(x, u_start, rows, dt, foh, mode, data, counters, work, states):
    """
    Take one fixed step per row of inputs (the input at each step's end) from x at u_start.

    x and `mode` are updated in place; `states` (rows x states, or 0 rows) receives each step's
    state. Return the number of steps taken: fewer than the rows if the vehicle rolled over.
    """
    u0 = work.u_previous
    n_inputs = u0.shape[0]
    for i in range(n_inputs):
        u0[i] = u_start[i]
    keep = states.shape[0] > 0
    for r in range(rows.shape[0]):
        fixed_step(x, u0, rows[r], dt, foh, mode, data, counters, work)
        if keep:
            for i in range(x.shape[0]):
                states[r, i] = x[i]
        for i in range(n_inputs):
            u0[i] = rows[r, i]
        if rolled_over(x, mode, data, work):
            return r + 1
    return rows.shape[0]


@_inline
def _acceleration(row, x, n, acc, cosines, sines):
    """Return a point's acceleration J q'' + (its quadratic part), road frame."""
    _, _, _, _, ay, az = _point(row, x, n, cosines, sines)
    ty, tz = int(row[P_TY]), int(row[P_TZ])
    if ty >= 0:
        ay += acc[ty]
    if tz >= 0:
        az += acc[tz]
    for k in range(2):
        a = int(row[P_SHEAR_A + 2 * k])
        if a >= 0:
            az += row[P_SHEAR_A_COEF + 2 * k] * acc[a]
    for k in range(int(row[P_LEVERS])):
        a, c, ly, lz = _lever(row, k, cosines, sines)
        ay -= c * acc[a] * lz
        az += c * acc[a] * ly
    return ay, az


@_inline
def _body_outputs(row, x, n, acc, cosines, sines, a_y, y, at):
    """Fill y[at:at + 6] with a point's y, vy, ay (+ a_y, inertial), z, vz, az."""
    py, pz, vy, vz, _, _ = _point(row, x, n, cosines, sines)
    ay, az = _acceleration(row, x, n, acc, cosines, sines)
    y[at], y[at + 1], y[at + 2] = py, vy, ay + a_y
    y[at + 3], y[at + 4], y[at + 5] = pz, vz, az


@_inline
def _angle_outputs(index, x, n, acc, y, at):
    y[at], y[at + 1], y[at + 2] = x[index], x[n + index], acc[index]
    return at + 3


@_jit
def outputs(x, u, mode, data, work, y):
    """
    Fill y with the outputs of state x under inputs u, the tyres in `mode`.

    In `physics.full_vehicle_nonlinear.output_names`'s order: the body's cg (y, z with their
    rates and accelerations, a_y added to the lateral ones), roll (and pitch); each axle's cg
    and roll; each bogie's pitch; each axle's spring, damper and tyre forces (left, then
    right), its tyres' lateral force and its link's (a rod's tension, a lateral spring's force
    on the axle); each wheel's contact.
    """
    evaluate(x, u, mode, data, 0.0, 0.0, work)
    const = data.constants
    n = int(const[G_N])
    n_axles = int(const[G_AXLES])
    a_y = u[4 * n_axles]
    acc, forces, cosines, sines, points = work.acc, work.forces, work.cosines, work.sines, \
        data.points
    angles = data.output_angles
    _body_outputs(points[int(const[G_BODY_CG])], x, n, acc, cosines, sines, a_y, y, 0)
    at = _angle_outputs(angles[0], x, n, acc, y, 6)
    if angles[1] >= 0:
        at = _angle_outputs(angles[1], x, n, acc, y, at)
    for axle in range(n_axles):
        _body_outputs(points[int(data.axles[axle][A_CG])], x, n, acc, cosines, sines, a_y, y, at)
        at = _angle_outputs(angles[2 + axle], x, n, acc, y, at + 6)
    for b in range(2 + n_axles, angles.shape[0]):
        at = _angle_outputs(angles[b], x, n, acc, y, at)
    for axle in range(n_axles):
        a = data.axles[axle]
        f = forces[axle]
        for side in range(2):
            y[at], y[at + 1], y[at + 2] = (f[F_SPRING + side], f[F_DAMPER + side],
                                           f[F_TYRE_VERTICAL + side])
            at += 3
        y[at] = f[F_TYRE_LATERAL] + f[F_TYRE_LATERAL + 1]
        if a[A_LINK_KIND] == LINK_LATERAL_SPRING:
            y[at + 1] = f[F_LINK]
        else:
            # The rod, a two-force member, holds the axle: its tension T pulls E towards S by
            # what the axle's Newton equation leaves over along the rod.
            sy, sz, _, _, _, _ = _point(points[int(a[A_ROD_S])], x, n, cosines, sines)
            ey, ez, _, _, _, _ = _point(points[int(a[A_ROD_E])], x, n, cosines, sines)
            dy, dz = sy - ey, sz - ez
            length = math.sqrt(dy * dy + dz * dz)
            cy, cz = _acceleration(points[int(a[A_CG])], x, n, acc, cosines, sines)
            mass = a[A_MASS]
            y[at + 1] = ((mass * cy - f[F_ON_AXLE_Y]) * dy
                         + (mass * cz - f[F_ON_AXLE_Z]) * dz) / length
        at += 2
    for axle in range(n_axles):
        y[at], y[at + 1] = forces[axle, F_CONTACT], forces[axle, F_CONTACT + 1]
        at += 2


@_jit_allocating
def outputs_of_rows(x, u, data, work, y):
    """Fill y (rows x outputs) for rows of states and inputs, the tyres' modes by the state."""
    mode = work.by_state
    for r in range(x.shape[0]):
        outputs(x[r], u[r], mode, data, work, y[r])
