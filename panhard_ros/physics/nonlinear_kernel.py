"""
The nonlinear roll-plane model's equations of motion and its fixed-step integrator, compiled.

`model.nonlinear` builds the parameter vector (`PARAMETER_NAMES`) and wraps these functions; they
are written in scalar Python that numba compiles once per machine (cached beside the source or
in NUMBA_CACHE_DIR), so that the node can integrate at 1 kHz with an 8th-order method: one
evaluation of the right-hand side costs well under a microsecond here, against about a
millisecond for the same arithmetic on small numpy arrays.

Every point's Jacobian d(position)/dq has identity columns for the axle's translation (y, z) and
three rotation columns (axle roll, rod angle, body roll), each the point's lever turned by +90 deg:
a force F at the point adds F to Q[y, z] and (column . F) to the three rotations.

Tyres: each has a mode, off the road (OFF) or on it, sticking (STICK) or sliding sideways
(SLIP_POS, SLIP_NEG: the contact moving +y or -y on the road). On the road its vertical force is
k_t c + c_t c' (c the compression) and its lateral force at most mu k_t c, Coulomb's friction on
the tyre's elastic load (mu = 0: no limit, the tyres always stick, as the thesis's do).
Sticking, the lateral force is the spring k_l to its anchor plus the damper c_l, the anchor
still; sliding, it is the limit against the slide, and the anchor is held where the spring
(with its damper) carries exactly that force (`hold_slides`, after every step). Off the road
both forces are zero and the anchor follows the contact point; a landing sticks with the spring
slack. Without the limit a tyre at zero load still carried half the axle's lateral force, lost it
all at lift-off and took it back on landing, and a slowly lifting wheel chattered on and off the
road hundreds of times.

Two switching functions per tyre: g = min(k_t c, F) (N), positive exactly where the tyre presses
on the road; and on the road |spring force| - mu k_t c while sticking, or while sliding the
anchor's rate along the slide, s v_y - mu k_t c' / k_l (the damper's rate left out), positive
exactly where it slides. c' takes the road's rate as the integration runs it (the secant of a
step's two samples, or none under a held input), so that it is the rate of the limit the slide
holds. The integrator keeps the modes through a step and locates each sign change to switch
there, so no step spans a lift-off, a landing or the start or end of a slide. SATURATED (statics,
and modes left to the state) limits the sticking law to the limit instead: the same force for a
load applied from rest, and for a state of a slide.
"""

from collections import namedtuple
import math

import numba
import numpy as np
from scipy.integrate import DOP853

PARAMETER_NAMES = (
    'sprung_mass', 'unsprung_mass', 'sprung_inertia', 'unsprung_inertia', 'gravity',
    'axle_end_sign', 'rod_length', 'e_y', 'e_z', 'cg_y', 'cg_z',
    'spring_rate', 'damping', 'tyre_stiffness', 'tyre_damping', 'tyre_lateral_stiffness',
    'tyre_lateral_damping',
    'spring_top_y_left', 'spring_top_y_right', 'spring_bottom_y_left', 'spring_bottom_y_right',
    'damper_top_y_left', 'damper_top_y_right', 'damper_bottom_y_left', 'damper_bottom_y_right',
    'element_top_z', 'tyre_y_left', 'tyre_y_right', 'tyre_z',
    'spring_free_length_left', 'spring_free_length_right',
    'tyre_free_compression_left', 'tyre_free_compression_right',
    # Derived once: 1 / (m_s + m_u), m_s / (m_s + m_u), m_s m_u / (m_s + m_u).
    'inverse_total_mass', 'sprung_share', 'reduced_mass',
    # Bump and rebound stops on each spring, from its length at rest.
    'spring_static_length_left', 'spring_static_length_right', 'bump_stop_clearance',
    'bump_stop_stiffness', 'rebound_stop_clearance', 'rebound_stop_stiffness',
    # Each spring's load at rest (N, + compression): a spring table's force is beyond it.
    'spring_static_force_left', 'spring_static_force_right',
    # Force tables (physics.tables): where each one's points start in the vector (abscissae, then
    # forces) and how many there are (0: the linear element).
    'spring_table_start', 'spring_table_points', 'damper_table_start', 'damper_table_points',
    'bump_stop_table_start', 'bump_stop_table_points', 'rebound_stop_table_start',
    'rebound_stop_table_points',
    # Road-tyre friction: |lateral| <= this x the elastic load k_t c (0: no limit).
    'tyre_friction',
)
(MS, MU, IS, IU, G, SIGN, L, EY, EZ, CGY, CGZ, K, C, KT, CT, KL, CL, SPRING_TOP, _, SPRING_BOTTOM,
 _, DAMPER_TOP, _, DAMPER_BOTTOM, _, TOP_Z, TYRE_Y, _, TYRE_Z, FREE_LENGTH, _, TYRE_FREE, _,
 INVERSE_TOTAL_MASS, SPRUNG_SHARE, REDUCED_MASS, STATIC_LENGTH, _, BUMP_CLEARANCE, BUMP_STIFFNESS,
 REBOUND_CLEARANCE, REBOUND_STIFFNESS, STATIC_FORCE, _, SPRING_TABLE, _, DAMPER_TABLE, _,
 BUMP_TABLE, _, REBOUND_TABLE, _, FRICTION) = range(len(PARAMETER_NAMES))
# The vector holds these, then the tables' points.
N_PARAMETERS = len(PARAMETER_NAMES)
TABLE_HEADERS = {'spring': SPRING_TABLE, 'damper': DAMPER_TABLE, 'bump_stop': BUMP_TABLE,
                 'rebound_stop': REBOUND_TABLE}

# Coordinates and state (as model.nonlinear names them).
Y_U, Z_U, ROLL_U, ROD_ANGLE, ROLL_S = range(5)
N_Q = 5
N_STATES = 12
# Inputs (as physics.roll_plane orders them). The rod's force is carried by the rigid rod: it does
# no work here.
(ROAD_LEFT, ROAD_RIGHT, RATE_LEFT, RATE_RIGHT, LATERAL_ACCELERATION, ROD_FORCE, ROD_EXTENSION,
 ROD_EXTENSION_RATE, ROD_EXTENSION_ACCELERATION, ANTI_ROLL_MOMENT) = range(10)
N_INPUTS = 10

# The `forces` vector every evaluation fills.
FORCE_FIELDS = (
    'spring_left', 'spring_right', 'damper_left', 'damper_right',
    'tyre_vertical_left', 'tyre_vertical_right', 'tyre_lateral_left', 'tyre_lateral_right',
    'in_contact_left', 'in_contact_right', 'switch_left', 'switch_right',
    'body_element_force_y', 'body_element_force_z', 'anchor_rate_left', 'anchor_rate_right',
)
(F_SPRING, _, F_DAMPER, _, F_TYRE_VERTICAL, _, F_TYRE_LATERAL, _, F_CONTACT, _, F_SWITCH, _,
 F_BODY_Y, F_BODY_Z, F_ANCHOR_RATE, _) = range(len(FORCE_FIELDS))
N_FORCES = len(FORCE_FIELDS)

# Tyre modes (see the module): imposed, or decided from the state (BY_STATE: on the road where
# g > 0, the lateral force then limited as SATURATED limits it).
BY_STATE = -1
OFF, STICK, SLIP_POS, SLIP_NEG, SATURATED = range(5)
# Switches: each tyre's contact (0, 1), then each tyre's slide (2, 3).
N_SWITCHES = 4

# The event counters `advance` keeps, per tyre (left, right).
COUNTER_FIELDS = ('lift_offs_left', 'lift_offs_right', 'landings_left', 'landings_right',
                  'airborne_left_s', 'airborne_right_s', 'switches_unresolved')
(LIFT_OFFS, _, LANDINGS, _, AIRBORNE_S, _, UNRESOLVED) = range(len(COUNTER_FIELDS))
N_COUNTERS = len(COUNTER_FIELDS)

# Dormand and Prince's 8th-order method (scipy's DOP853 coefficients, its 8th-order solution),
# used with a fixed step. Module constants: numba compiles them in.
N_STAGES = len(DOP853.B)
RK_A = np.ascontiguousarray(DOP853.A, dtype=float)
RK_B = np.ascontiguousarray(DOP853.B, dtype=float)
RK_C = np.ascontiguousarray(DOP853.C, dtype=float)
# The classical 4th-order Runge-Kutta method, the faster fixed step (integration.method rk4).
RK4_A = np.array([[0.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0],
                  [0.0, 0.0, 1.0, 0.0]])
RK4_B = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0
RK4_C = np.array([0.0, 0.5, 0.5, 1.0])
# The methods by their codes (Work.method: their places in `nonlinear.INTEGRATION_METHODS`, which
# this module does not import, as bench_kernel_flags loads copies of it alone). DOP853 places a
# switch by stepping to each trial time; RK4 on the step's cubic Hermite interpolant (its
# start's and end's states and derivatives: one evaluation more, the end's, in Work.stages' row
# DENSE_ROW).
DOP853_METHOD, RK4_METHOD = range(2)
DENSE_ROW = len(RK4_B)
MAX_SWITCHES_PER_STEP = 16
ROOT_TOLERANCE_S = 1e-14

# LLVM's fast-math flags, all but reassociation. With `reassoc` beside the others (fastmath=True)
# the code numba compiles in a process and the code it loads from its cache are generated apart,
# and give different bits: 8 s of a rough-road lane change part from row 696 on. Without it a
# fresh compile and the cache agree to the bit (test_nonlinear_kernel). What each flag buys:
# bench/bench_kernel_flags.py, doc/performance.md. _nrt=False: these functions allocate nothing,
# and without numba's runtime they take their arrays as plain pointers. With it, every call into
# `evaluate` paid an atomic increment and decrement of each array's reference count that numba's
# pruning pass leaves in branching code (numba/numba#2350): 7-8 us a step against 3.2 us.
FASTMATH = frozenset({'nnan', 'ninf', 'nsz', 'arcp', 'contract', 'afn'})
_jit = numba.njit(cache=True, fastmath=set(FASTMATH), nogil=True, _nrt=False)
_inline = numba.njit(cache=True, fastmath=set(FASTMATH), nogil=True, inline='always', _nrt=False)
_jit_allocating = numba.njit(cache=True, fastmath=set(FASTMATH), nogil=True)

# The work arrays of one integration (a namedtuple of arrays: numba reads its fields).
Work = namedtuple('Work', 'stages x u forces acc gen trial end g u_previous by_state g_start '
                  'g_end slope method')


def make_work(method: int = DOP853_METHOD) -> Work:
    """Allocate the work arrays `rk_step`, `fixed_step` and `advance` use, by `method`."""
    return Work(np.zeros((N_STAGES, N_STATES)), np.zeros(N_STATES), np.zeros(N_INPUTS),
                np.zeros(N_FORCES), np.zeros(N_Q), np.zeros(N_Q),
                np.zeros(N_STATES), np.zeros(N_STATES), np.zeros(N_SWITCHES), np.zeros(N_INPUTS),
                np.full(2, BY_STATE, dtype=np.int64), np.zeros(N_SWITCHES), np.zeros(N_SWITCHES),
                np.zeros(2), np.array([method], dtype=np.int64))


@_inline
def _solve_mass(b_y, b_z, b_roll_u, b_rod, b_roll_s, ru_y, ru_z, al_y, al_z, rs_y, rs_z, p, acc):
    """
    Solve M q'' = b into acc, M = m_s J^T J + diag(m_u, m_u, I_u, 0, I_s) (see `mass_matrix`).

    J = [I | R], R's columns the sprung cg's rotation columns (ru, al, rs). Eliminating the
    translations, whose block is (m_s + m_u) I, leaves the rotations' Schur complement
    S = m_s m_u / (m_s + m_u) R^T R + diag(I_u, 0, I_s), a 3 x 3 solved by its adjugate.
    """
    ms = p[MS]
    reduced, share, inverse_mass = p[REDUCED_MASS], p[SPRUNG_SHARE], p[INVERSE_TOTAL_MASS]
    s00 = reduced * (ru_y * ru_y + ru_z * ru_z) + p[IU]
    s01 = reduced * (ru_y * al_y + ru_z * al_z)
    s02 = reduced * (ru_y * rs_y + ru_z * rs_z)
    s11 = reduced * (al_y * al_y + al_z * al_z)
    s12 = reduced * (al_y * rs_y + al_z * rs_z)
    s22 = reduced * (rs_y * rs_y + rs_z * rs_z) + p[IS]
    r0 = b_roll_u - share * (ru_y * b_y + ru_z * b_z)
    r1 = b_rod - share * (al_y * b_y + al_z * b_z)
    r2 = b_roll_s - share * (rs_y * b_y + rs_z * b_z)
    c00 = s11 * s22 - s12 * s12
    c01 = s02 * s12 - s01 * s22
    c02 = s01 * s12 - s02 * s11
    c11 = s00 * s22 - s02 * s02
    c12 = s01 * s02 - s00 * s12
    c22 = s00 * s11 - s01 * s01
    inverse = 1.0 / (s00 * c00 + s01 * c01 + s02 * c02)
    a_ru = (c00 * r0 + c01 * r1 + c02 * r2) * inverse
    a_al = (c01 * r0 + c11 * r1 + c12 * r2) * inverse
    a_rs = (c02 * r0 + c12 * r1 + c22 * r2) * inverse
    acc[Y_U] = (b_y - ms * (ru_y * a_ru + al_y * a_al + rs_y * a_rs)) * inverse_mass
    acc[Z_U] = (b_z - ms * (ru_z * a_ru + al_z * a_al + rs_z * a_rs)) * inverse_mass
    acc[ROLL_U] = a_ru
    acc[ROD_ANGLE] = a_al
    acc[ROLL_S] = a_rs


@_inline
def _levers(x, u, p):
    """
    Return the rotations and levers of a pose under inputs u (the rod's extension).

    (cos, sin) of the axle's and the body's roll, E from the axle cg, the rod E -> S and its
    rod-angle column, the sprung cg from S. Each lever turned by +90 deg is its rotation's
    Jacobian column.
    """
    thu, al, ths = x[2], x[3], x[4]
    cu, su = math.cos(thu), math.sin(thu)
    ca, sa = math.cos(al), math.sin(al)
    cs, ss = math.cos(ths), math.sin(ths)
    sign, length = p[SIGN], p[L] + u[ROD_EXTENSION]
    ely, elz = cu * p[EY] - su * p[EZ], su * p[EY] + cu * p[EZ]
    rod_y, rod_z = -sign * length * ca, length * sa
    ral_y, ral_z = sign * length * sa, length * ca
    gly, glz = cs * p[CGY] - ss * p[CGZ], ss * p[CGY] + cs * p[CGZ]
    return cu, su, cs, ss, ely, elz, rod_y, rod_z, ral_y, ral_z, gly, glz


@_inline
def _table(p, header, value):
    """
    Return table `header`'s force at `value`: linear between points, along the end segments out.

    The segment is the last whose first point is at or below `value` (the first below the
    table), as physics.tables.Table.value has it.
    """
    start, n = int(p[header]), int(p[header + 1])
    forces = start + n
    i = 0
    while i < n - 2 and value >= p[start + i + 1]:
        i += 1
    x0 = p[start + i]
    f0 = p[forces + i]
    return f0 + (p[forces + i + 1] - f0) * (value - x0) / (p[start + i + 1] - x0)


@_inline
def _spring_force(length, side, p):
    """
    Return a spring's force at `length` (N, + in compression), with its stops.

    Linear (free length and rate) or, with a spring table, the static load plus the table at
    the compression from the static length. The bump stop adds its stiffness times (or its
    table at) the compression beyond the static length plus its clearance; the rebound stop
    pulls back likewise beyond the extension clearance. The force stays continuous where a stop
    engages (its stiffness does not).
    """
    compression = p[STATIC_LENGTH + side] - length
    if p[SPRING_TABLE + 1] > 0.0:
        force = p[STATIC_FORCE + side] + _table(p, SPRING_TABLE, compression)
    else:
        force = p[K] * (p[FREE_LENGTH + side] - length)
    bump = compression - p[BUMP_CLEARANCE]
    if bump > 0.0:
        if p[BUMP_TABLE + 1] > 0.0:
            force += _table(p, BUMP_TABLE, bump)
        else:
            force += p[BUMP_STIFFNESS] * bump
    rebound = -compression - p[REBOUND_CLEARANCE]
    if rebound > 0.0:
        if p[REBOUND_TABLE + 1] > 0.0:
            force -= _table(p, REBOUND_TABLE, rebound)
        else:
            force -= p[REBOUND_STIFFNESS] * rebound
    return force


@_inline
def _tyre(x, u, p, side, cu, su):
    """
    Return a tyre's contact point and force law.

    (lever y, roll column y, z, velocity y, z, compression c, F, g): F = k_t c + c_t c' is the
    vertical force it would press with (unclamped), g = min(k_t c, F) its switching function.
    """
    cly = cu * p[TYRE_Y + side] - su * p[TYRE_Z]
    clz = su * p[TYRE_Y + side] + cu * p[TYRE_Z]
    vy = x[5] - clz * x[7]
    vz = x[6] + cly * x[7]
    compression = u[ROAD_LEFT + side] - (x[1] + clz) + p[TYRE_FREE + side]
    vertical = p[KT] * compression + p[CT] * (u[RATE_LEFT + side] - vz)
    return (cly, -clz, cly, vy, vz, compression, vertical,
            min(p[KT] * compression, vertical))


@_inline
def _friction_limit(p, compression):
    """Return the largest lateral force a tyre on the road takes: mu k_t c (N)."""
    return p[FRICTION] * p[KT] * max(compression, 0.0)


@_inline
def _on_road(mode_side, g):
    """Return whether a tyre of this mode (BY_STATE: its g decides) is on the road."""
    return mode_side >= STICK or (mode_side == BY_STATE and g > 0.0)


@_inline
def _slide_sign(mode_side):
    return 1.0 if mode_side == SLIP_POS else -1.0


@_inline
def _sliding(mode_side):
    return mode_side == SLIP_POS or mode_side == SLIP_NEG


@_inline
def _pull(x, p, side, cly, vy):
    """Return a tyre's spring and damper force towards its anchor (N, + pulling the tyre -y)."""
    return p[KL] * ((x[0] + cly) - x[10 + side]) + p[CL] * vy


@_inline
def _lateral(x, p, side, mode_side, cly, vy, compression):
    """
    Return a tyre on the road's lateral force and its anchor's rate (see the module).

    Sliding, the force is friction's and the anchor moves with the contact point (`hold_slides`
    keeps it where the spring holds that force).
    """
    spring = -_pull(x, p, side, cly, vy)
    if p[FRICTION] <= 0.0 or mode_side == STICK:
        return spring, 0.0
    limit = _friction_limit(p, compression)
    if _sliding(mode_side):
        return -_slide_sign(mode_side) * limit, vy
    return max(-limit, min(limit, spring)), 0.0   # SATURATED, BY_STATE


@_jit
def evaluate(x, u, mode, p, extra_y, extra_z, acc, forces, gen):
    """
    Evaluate the model in state x under inputs u: accelerations, element forces, Q.

    `mode` (2 ints) imposes each tyre's contact (1) or not (0), or leaves it to the state
    (BY_STATE). (extra_y, extra_z) is an added force at the sprung cg (statics). Fills
    `acc` (q''), `forces` (FORCE_FIELDS) and `gen` (Q without the velocity-quadratic term).
    """
    yu, zu = x[0], x[1]
    wu, wal, ws = x[7], x[8], x[9]
    cu, su, cs, ss, ely, elz, rod_y, rod_z, ral_y, ral_z, gly, glz = _levers(x, u, p)
    eru_y, eru_z = -elz, ely
    s_y, s_z = yu + ely + rod_y, zu + elz + rod_z
    # The rod's extension e moves S along the rod: S' gains e' n, S'' gains e'' n + 2 e' al' n_al
    # (n the rod's unit vector, n_al its rod-angle derivative): the body's prescribed motion.
    length = p[L] + u[ROD_EXTENSION]
    ext_rate, ext_acc = u[ROD_EXTENSION_RATE], u[ROD_EXTENSION_ACCELERATION]
    n_y, n_z = rod_y / length, rod_z / length
    drive_vy, drive_vz = ext_rate * n_y, ext_rate * n_z
    drive_ay = ext_acc * n_y + 2.0 * ext_rate * wal * ral_y / length
    drive_az = ext_acc * n_z + 2.0 * ext_rate * wal * ral_z / length
    # Q accumulates in scalars (no stores on its dependency chains).
    q_y = q_z = q_roll_u = q_rod = q_roll_s = 0.0
    body_fy = body_fz = 0.0
    top_z = p[TOP_Z]
    # Springs and dampers: top on the body, bottom on the axle, forces positive in compression.
    for element in range(4):
        side = element % 2
        if element < 2:
            top_y, bottom_y = p[SPRING_TOP + side], p[SPRING_BOTTOM + side]
        else:
            top_y, bottom_y = p[DAMPER_TOP + side], p[DAMPER_BOTTOM + side]
        tly, tlz = cs * top_y - ss * top_z, ss * top_y + cs * top_z
        bly, blz = cu * bottom_y, su * bottom_y
        dy = (s_y + tly) - (yu + bly)
        dz = (s_z + tlz) - (zu + blz)
        distance = math.sqrt(dy * dy + dz * dz)
        inverse = 1.0 / distance
        ay, az = dy * inverse, dz * inverse
        # Relative Jacobian (top - bottom): no translation columns.
        ru_y, ru_z = eru_y + blz, eru_z - bly
        rs_y, rs_z = -tlz, tly
        if element < 2:
            f = _spring_force(distance, side, p)
            forces[F_SPRING + side] = f
        else:
            rate = (ay * (ru_y * wu + ral_y * wal + rs_y * ws + drive_vy)
                    + az * (ru_z * wu + ral_z * wal + rs_z * ws + drive_vz))
            if p[DAMPER_TABLE + 1] > 0.0:
                f = _table(p, DAMPER_TABLE, -rate)   # the table's velocity: + in compression
            else:
                f = -p[C] * rate
            forces[F_DAMPER + side] = f
        fy, fz = f * ay, f * az
        body_fy += fy
        body_fz += fz
        q_roll_u += ru_y * fy + ru_z * fz
        q_rod += ral_y * fy + ral_z * fz
        q_roll_s += rs_y * fy + rs_z * fz
    forces[F_BODY_Y] = body_fy
    forces[F_BODY_Z] = body_fz
    # Tyres: contact points on the axle.
    for side in range(2):
        cly, cru_y, cru_z, vy, _, compression, vertical, g = _tyre(x, u, p, side, cu, su)
        forces[F_SWITCH + side] = g
        if _on_road(mode[side], g):
            lateral, anchor_rate = _lateral(x, p, side, mode[side], cly, vy, compression)
            forces[F_TYRE_VERTICAL + side] = vertical
            forces[F_TYRE_LATERAL + side] = lateral
            forces[F_CONTACT + side] = 1.0
            forces[F_ANCHOR_RATE + side] = anchor_rate
            q_y += lateral
            q_z += vertical
            q_roll_u += cru_y * lateral + cru_z * vertical
        else:
            forces[F_TYRE_VERTICAL + side] = 0.0
            forces[F_TYRE_LATERAL + side] = 0.0
            forces[F_CONTACT + side] = 0.0
            forces[F_ANCHOR_RATE + side] = vy
    # The sprung cg's Jacobian's rotation columns: E's (axle roll), the rod's, its own lever's.
    rs_y, rs_z = -glz, gly
    ms = p[MS]
    # Gravity, the d'Alembert force of a_y and the extra force, on the sprung cg and the axle.
    a_y = u[LATERAL_ACCELERATION]
    fy = -ms * a_y + extra_y
    fz = -ms * p[G] + extra_z
    q_y += fy - p[MU] * a_y
    q_z += fz - p[MU] * p[G]
    q_roll_u += eru_y * fy + eru_z * fz
    q_rod += ral_y * fy + ral_z * fz
    q_roll_s += rs_y * fy + rs_z * fz
    # The anti-roll moment: on the body, its reaction on the axle.
    moment = u[ANTI_ROLL_MOMENT]
    q_roll_s += moment
    q_roll_u -= moment
    gen[Y_U], gen[Z_U], gen[ROLL_U], gen[ROD_ANGLE], gen[ROLL_S] = (q_y, q_z, q_roll_u, q_rod,
                                                                    q_roll_s)
    # The sprung cg's acceleration quadratic in the velocities: -(w^2 lever) per rotation, and
    # the extension's drive.
    qy = drive_ay - (wu * wu * ely + wal * wal * rod_y + ws * ws * gly)
    qz = drive_az - (wu * wu * elz + wal * wal * rod_z + ws * ws * glz)
    # M q'' = Q - m_s J^T quadratic.
    _solve_mass(q_y - ms * qy, q_z - ms * qz, q_roll_u - ms * (eru_y * qy + eru_z * qz),
                q_rod - ms * (ral_y * qy + ral_z * qz), q_roll_s - ms * (rs_y * qy + rs_z * qz),
                eru_y, eru_z, ral_y, ral_z, rs_y, rs_z, p, acc)


@_inline
def derivative(x, u, mode, p, out, row, acc, forces, gen):
    """Fill out[row] = x' = [q', q'', the anchors' rates] (see `evaluate`)."""
    evaluate(x, u, mode, p, 0.0, 0.0, acc, forces, gen)
    for i in range(N_Q):
        out[row, i] = x[N_Q + i]
        out[row, N_Q + i] = acc[i]
    out[row, 10] = forces[F_ANCHOR_RATE]
    out[row, 11] = forces[F_ANCHOR_RATE + 1]


@_inline
def _inputs_at(u0, u1, fraction, foh, u):
    if foh:
        for i in range(N_INPUTS):
            u[i] = u0[i] + fraction * (u1[i] - u0[i])
    else:
        for i in range(N_INPUTS):
            u[i] = u0[i]


@_jit
def _rk_stages(x, u0, u1, dt, foh, t0, h, mode, p, work, x_out, rk_a, rk_b, rk_c):
    """One explicit Runge-Kutta step of the tableau (rk_a, rk_b, rk_c), its stages in work."""
    k = work.stages
    xs, u, acc, forces, gen = work.x, work.u, work.acc, work.forces, work.gen
    # Loops with the state index innermost: contiguous rows of k, which the compiler vectorises.
    for s in range(rk_b.shape[0]):
        for i in range(N_STATES):
            xs[i] = 0.0
        for j in range(s):
            a = rk_a[s, j]
            for i in range(N_STATES):
                xs[i] += a * k[j, i]
        for i in range(N_STATES):
            xs[i] = x[i] + h * xs[i]
        _inputs_at(u0, u1, (t0 + rk_c[s] * h) / dt, foh, u)
        derivative(xs, u, mode, p, k, s, acc, forces, gen)
    for i in range(N_STATES):
        x_out[i] = 0.0
    for s in range(rk_b.shape[0]):
        b = rk_b[s]
        for i in range(N_STATES):
            x_out[i] += b * k[s, i]
    for i in range(N_STATES):
        x_out[i] = x[i] + h * x_out[i]


@_jit
def rk_step(x, u0, u1, dt, foh, t0, h, mode, p, work, x_out):
    """
    One step of length h from x at t0 into a fixed step [0, dt] into x_out, by work.method.

    The inputs run from u0 at 0 to u1 at dt (foh: linearly; zoh: u0 held); the tyre modes stay
    `mode` throughout.
    """
    if work.method[0] == RK4_METHOD:
        _rk_stages(x, u0, u1, dt, foh, t0, h, mode, p, work, x_out, RK4_A, RK4_B, RK4_C)
    else:
        _rk_stages(x, u0, u1, dt, foh, t0, h, mode, p, work, x_out, RK_A, RK_B, RK_C)


@_inline
def hermite(x, work, h, tau, x_out):
    """
    Put into x_out the state at tau into a step of h from x, on its cubic Hermite interpolant.

    From the step's start (x, its derivative the first stage) and end (work.end, its
    derivative in the stages' row DENSE_ROW). Either kernel's (their Work has these fields).
    """
    k = work.stages
    if tau >= h:
        for i in range(x.shape[0]):
            x_out[i] = work.end[i]
        return
    s = tau / h
    r = 1.0 - s
    h01, h10, h11 = s * s * (3.0 - 2.0 * s), h * s * r * r, -h * s * s * r
    # As x plus an increment (the start's weight 1 - h01 folded in), as a step is: a state a
    # hair into the step moves from x the way its rates point, not by the rounding of a sum.
    for i in range(x.shape[0]):
        x_out[i] = x[i] + (h01 * (work.end[i] - x[i]) + h10 * k[0, i] + h11 * k[DENSE_ROW, i])


@_jit
def switching(x, u, slope, mode, p, g):
    """
    Fill g (N_SWITCHES) with the switching functions under `mode` (see the module).

    g[side] > 0: the tyre presses on the road; g[2 + side] > 0: it slides (-1 where it cannot:
    off the road, no friction limit, or a saturated law). `slope` (2) is the rate of the road
    under each tyre as the integration runs it, which a slide's end compares with the contact's.
    """
    cu, su = math.cos(x[2]), math.sin(x[2])
    mu = p[FRICTION]
    for side in range(2):
        cly, _, _, vy, vz, compression, _, contact = _tyre(x, u, p, side, cu, su)
        g[side] = contact
        m = mode[side]
        if mu <= 0.0 or m < STICK or m == SATURATED:
            g[2 + side] = -1.0
        elif m == STICK:
            g[2 + side] = abs(_pull(x, p, side, cly, vy)) - _friction_limit(p, compression)
        else:
            # The anchor's rate along the slide, were the spring to hold the limit.
            g[2 + side] = (_slide_sign(m) * vy
                           - mu * p[KT] * (slope[side] - vz) / p[KL])


@_inline
def _hold_slide(x, u, p, side, s, cu, su):
    """Put a sliding tyre's anchor where its spring holds the friction force s mu k_t c."""
    cly, _, _, vy, _, compression, _, _ = _tyre(x, u, p, side, cu, su)
    x[10 + side] = (x[0] + cly) - (s * _friction_limit(p, compression) - p[CL] * vy) / p[KL]


@_jit
def hold_slides(x, u, mode, p):
    """Hold each sliding tyre's anchor on the friction limit (in place; see the module)."""
    cu, su = math.cos(x[2]), math.sin(x[2])
    for side in range(2):
        if _sliding(mode[side]):
            _hold_slide(x, u, p, side, _slide_sign(mode[side]), cu, su)


@_jit
def switch(x, u, mode, p, k):
    """
    Switch `mode` across switch k at state x (in place; the anchor set where it must be).

    A landing starts to stick with the spring slack where friction is limited (off the road the
    tread is free); a slide starts in the direction the spring pulls the contact from its
    anchor (slack, the direction the contact moves); a slide that stops leaves the spring
    holding the friction force it ended on. The slides are held first (`hold_slides`): a
    lift-off from a slide keeps the spring it had.
    """
    hold_slides(x, u, mode, p)
    cu, su = math.cos(x[2]), math.sin(x[2])
    side = k % 2
    cly, _, _, vy, _, _, _, _ = _tyre(x, u, p, side, cu, su)
    contact_y = x[0] + cly
    if k < 2:
        if mode[side] >= STICK:
            mode[side] = OFF
        else:
            mode[side] = STICK
            if p[FRICTION] > 0.0:
                x[10 + side] = contact_y
    elif mode[side] == STICK:
        # The way the spring pulls, or, slack (a slide from a landing), the way the contact moves.
        pull = _pull(x, p, side, cly, vy)
        forward = pull > 0.0 if pull != 0.0 else vy > 0.0
        mode[side] = SLIP_POS if forward else SLIP_NEG
        _hold_slide(x, u, p, side, _slide_sign(mode[side]), cu, su)
    else:
        mode[side] = STICK   # from the limit hold_slides put it on


@_inline
def switch_active(mode, k):
    """Return whether switch k is on: tyre k on the road (k < 2), tyre k - 2 sliding."""
    return mode[k] >= STICK if k < 2 else mode[k - 2] == SLIP_POS or mode[k - 2] == SLIP_NEG


@_jit
def _g_after(x, u0, u1, dt, foh, t0, h, mode, p, work, k, dense, step):
    """
    Return switch k's g at h into the step of `step` from x at t0 (its state in work.trial).

    Dense: on the step's interpolant (`hermite`); else after a step of h.
    """
    if dense:
        hermite(x, work, step, h, work.trial)
    else:
        rk_step(x, u0, u1, dt, foh, t0, h, mode, p, work, work.trial)
    _inputs_at(u0, u1, (t0 + h) / dt, foh, work.u)
    switching(work.trial, work.u, work.slope, mode, p, work.g)
    return work.g[k]


@_jit
def fixed_step(x, u0, u1, dt, foh, mode, p, counters, work):
    """
    Advance x (in place) by one fixed step dt, switching tyre modes where a g changes sign.

    `mode` (2 ints, see the module) is carried from step to step and updated here; `counters`
    (COUNTER_FIELDS) count lift-offs and landings and sum each tyre's time off the road.
    """
    dense = work.method[0] == RK4_METHOD
    t = 0.0
    switches = 0
    g_start, g_end = work.g_start, work.g_end
    # The road's rate as the step runs it (a slide's end): its samples' secant, or held.
    for side in range(2):
        work.slope[side] = ((u1[ROAD_LEFT + side] - u0[ROAD_LEFT + side]) / dt) if foh else 0.0
    # A held road steps at the sample: a slide goes on from the limit it steps to.
    _inputs_at(u0, u1, 0.0, foh, work.u)
    hold_slides(x, work.u, mode, p)
    # A switching function already on the other side as the step starts (the road's rate steps
    # at a sample, and a slide's end with it): switch here, before the step, as the reference
    # does where it restarts. The step's end alone would miss a slide that ends and starts again
    # within the step.
    switching(x, work.u, work.slope, mode, p, g_start)
    for k in range(N_SWITCHES):
        if (g_start[k] > 0.0) != switch_active(mode, k):
            if k < 2:
                counters[(LIFT_OFFS if mode[k] >= STICK else LANDINGS) + k] += 1.0
            switch(x, work.u, mode, p, k)
            switches += 1
            switching(x, work.u, work.slope, mode, p, g_start)
    while True:
        h = dt - t
        rk_step(x, u0, u1, dt, foh, t, h, mode, p, work, work.end)
        _inputs_at(u0, u1, 1.0, foh, work.u)
        switching(work.end, work.u, work.slope, mode, p, g_end)
        # The earliest change of sign among the switches whose g disagrees with their mode.
        disagree = False
        for k in range(N_SWITCHES):
            if (g_end[k] > 0.0) != switch_active(mode, k):
                disagree = True
        first_k = -1
        first_time = h
        if disagree and switches < MAX_SWITCHES_PER_STEP:
            if dense:   # the interpolant's last datum: the end's derivative
                derivative(work.end, work.u, mode, p, work.stages, DENSE_ROW, work.acc,
                           work.forces, work.gen)
            # g at the step's start, needed only where a switch is to be placed.
            _inputs_at(u0, u1, t / dt, foh, work.u)
            switching(x, work.u, work.slope, mode, p, g_start)
            for k in range(N_SWITCHES):
                active = switch_active(mode, k)
                if (g_end[k] > 0.0) == active:
                    continue
                if (g_start[k] > 0.0) != active:
                    # Already on the other side (a graze within the last step): switch now.
                    root = 0.0
                else:
                    # Illinois regula falsi on the step length.
                    lo, hi, g_lo, g_hi = 0.0, h, g_start[k], g_end[k]
                    root = hi
                    kept = 0
                    for _ in range(100):
                        if hi - lo <= ROOT_TOLERANCE_S:
                            break
                        trial = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
                        if not lo < trial < hi:
                            trial = 0.5 * (lo + hi)
                        g_trial = _g_after(x, u0, u1, dt, foh, t, trial, mode, p, work, k,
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
                    root = hi   # just past the switch: g there has the new mode's sign
                if root < first_time or first_k < 0:
                    first_k, first_time = k, root
        elif disagree:
            counters[UNRESOLVED] += 1.0
        if first_k < 0:
            for side in range(2):
                if mode[side] == OFF:
                    counters[AIRBORNE_S + side] += h
            for i in range(N_STATES):
                x[i] = work.end[i]
            _inputs_at(u0, u1, 1.0, foh, work.u)
            hold_slides(x, work.u, mode, p)
            return switches
        if first_time > 0.0:
            if dense:
                hermite(x, work, h, first_time, work.trial)
            else:
                rk_step(x, u0, u1, dt, foh, t, first_time, mode, p, work, work.trial)
            for i in range(N_STATES):
                x[i] = work.trial[i]
            for side in range(2):
                if mode[side] == OFF:
                    counters[AIRBORNE_S + side] += first_time
        t += first_time
        if first_k < 2:
            counters[(LIFT_OFFS if mode[first_k] >= STICK else LANDINGS) + first_k] += 1.0
        _inputs_at(u0, u1, t / dt, foh, work.u)
        switch(x, work.u, mode, p, first_k)
        switches += 1
        if t >= dt:
            return switches


# The outputs `outputs` fills: the linear models' names (physics.roll_plane), then the contacts.
OUTPUT_NAMES = (
    'sprung_y_m', 'sprung_z_m', 'sprung_roll_rad', 'sprung_vy_m_per_s', 'sprung_vz_m_per_s',
    'sprung_vroll_rate_rad_per_s', 'sprung_ay_m_per_s2', 'sprung_az_m_per_s2',
    'sprung_aroll_rad_per_s2', 'unsprung_y_m', 'unsprung_z_m', 'unsprung_roll_rad',
    'unsprung_vy_m_per_s', 'unsprung_vz_m_per_s', 'unsprung_vroll_rate_rad_per_s',
    'unsprung_ay_m_per_s2', 'unsprung_az_m_per_s2', 'unsprung_aroll_rad_per_s2',
    'spring_left', 'spring_right', 'damper_left', 'damper_right', 'tyre_left', 'tyre_right',
    'tyre_lateral', 'panhard_rod', 'tyre_left_in_contact', 'tyre_right_in_contact',
)
N_OUTPUTS = len(OUTPUT_NAMES)


@_jit
def outputs(x, u, mode, p, acc, forces, gen, y):
    """
    Fill y (OUTPUT_NAMES) for state x under inputs u, the tyres in `mode`.

    As the linear models give them: positions in the road frame, accelerations inertial (a_y
    added to the lateral ones), forces positive in compression with their static share, the
    road's lateral force on both tyres (+ left), the rod's axial force (+ in tension).
    """
    evaluate(x, u, mode, p, 0.0, 0.0, acc, forces, gen)
    yu, zu, vyu, vzu, wu, wal, ws = x[0], x[1], x[5], x[6], x[7], x[8], x[9]
    _, _, _, _, ely, elz, rod_y, rod_z, ral_y, ral_z, gly, glz = _levers(x, u, p)
    eru_y, eru_z, rs_y, rs_z = -elz, ely, -glz, gly
    a_y = u[LATERAL_ACCELERATION]
    length = p[L] + u[ROD_EXTENSION]
    ext_rate, ext_acc = u[ROD_EXTENSION_RATE], u[ROD_EXTENSION_ACCELERATION]
    # The sprung cg: J q' and J q'' + the velocity-quadratic part, and the extension's drive.
    vy = vyu + eru_y * wu + ral_y * wal + rs_y * ws + ext_rate * rod_y / length
    vz = vzu + eru_z * wu + ral_z * wal + rs_z * ws + ext_rate * rod_z / length
    ay = (acc[Y_U] + eru_y * acc[ROLL_U] + ral_y * acc[ROD_ANGLE] + rs_y * acc[ROLL_S]
          - (wu * wu * ely + wal * wal * rod_y + ws * ws * gly)
          + (ext_acc * rod_y + 2.0 * ext_rate * wal * ral_y) / length)
    az = (acc[Z_U] + eru_z * acc[ROLL_U] + ral_z * acc[ROD_ANGLE] + rs_z * acc[ROLL_S]
          - (wu * wu * elz + wal * wal * rod_z + ws * ws * glz)
          + (ext_acc * rod_z + 2.0 * ext_rate * wal * ral_z) / length)
    values = (yu + ely + rod_y + gly, zu + elz + rod_z + glz, x[4], vy, vz, ws, ay + a_y, az,
              acc[ROLL_S], yu, zu, x[2], vyu, vzu, wu, acc[Y_U] + a_y, acc[Z_U], acc[ROLL_U])
    for i in range(18):
        y[i] = values[i]
    y[18], y[19] = forces[F_SPRING], forces[F_SPRING + 1]
    y[20], y[21] = forces[F_DAMPER], forces[F_DAMPER + 1]
    y[22], y[23] = forces[F_TYRE_VERTICAL], forces[F_TYRE_VERTICAL + 1]
    y[24] = forces[F_TYRE_LATERAL] + forces[F_TYRE_LATERAL + 1]
    # The rod, a two-force member, holds the body: its force on S is what the body's Newton
    # equation leaves over, -T along E -> S.
    ms = p[MS]
    rod_fy = ms * ay - forces[F_BODY_Y] + ms * a_y
    rod_fz = ms * az - forces[F_BODY_Z] + ms * p[G]
    y[25] = -(rod_fy * rod_y + rod_fz * rod_z) / length
    y[26], y[27] = forces[F_CONTACT], forces[F_CONTACT + 1]


@_jit_allocating
def outputs_of_rows(x, u, p, y):
    """Fill y (rows x N_OUTPUTS) for rows of states and inputs, the tyres' modes by the state."""
    acc, forces, gen = np.zeros(N_Q), np.zeros(N_FORCES), np.zeros(N_Q)
    mode = np.full(2, BY_STATE, dtype=np.int64)
    for n in range(x.shape[0]):
        outputs(x[n], u[n], mode, p, acc, forces, gen, y[n])


@_jit
def rolled_over(x, u, mode, p):
    """
    Return whether the vehicle has rolled over: a tyre off the road, the cg beyond the other.

    Past that the weight's moment about the remaining contact rolls it further: it does not
    come back under gravity alone.
    """
    if (mode[0] >= STICK) == (mode[1] >= STICK):
        return False
    yu = x[0]
    cu, su, _, _, ely, _, rod_y, _, _, _, gly, _ = _levers(x, u, p)
    cg_y = yu + ely + rod_y + gly
    total_y = (p[MS] * cg_y + p[MU] * yu) / (p[MS] + p[MU])
    loaded = 1 if mode[0] < STICK else 0
    contact_y = yu + cu * p[TYRE_Y + loaded] - su * p[TYRE_Z]
    return total_y < contact_y if loaded == 1 else total_y > contact_y


@_jit
def advance(x, u_start, rows, dt, foh, mode, p, counters, work, states):
    """
    Take one fixed step per row of inputs (the input at each step's end) from x at u_start.

    x and `mode` are updated in place; `states` (rows x 12, or 0 rows) receives each step's state.
    Return the number of steps taken: fewer than the rows if the vehicle rolled over (it stops).
    """
    u0 = work.u_previous
    for i in range(N_INPUTS):
        u0[i] = u_start[i]
    keep = states.shape[0] > 0
    for n in range(rows.shape[0]):
        fixed_step(x, u0, rows[n], dt, foh, mode, p, counters, work)
        if keep:
            for i in range(N_STATES):
                states[n, i] = x[i]
        for i in range(N_INPUTS):
            u0[i] = rows[n, i]
        if rolled_over(x, rows[n], mode, p):
            return n + 1
    return rows.shape[0]
