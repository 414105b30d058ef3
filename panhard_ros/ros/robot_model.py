"""
The vehicle as a robot model: a URDF of its parameters and its joint values.

The roll plane's (`urdf`, `joint_positions`) and a full vehicle's (`full_vehicle_urdf`,
`full_vehicle_joint_positions`).

Two planar chains from the road frame (REP 103), one per mass, each a lateral and a vertical
prismatic joint and a revolute roll joint about +x, put the sprung mass (`sprung_mass`, at its
cg) and the axle (`unsprung_mass`, at its cg) exactly where the model has them, whatever the
model (the 9-DOF model's rod is not rigid, so the body is not hung from the rod). The Panhard
rod (`panhard_rod`) turns about its axle-end joint E on the axle, its +y axis along E -> S. The
wheels, the rod's body-end joint S and the springs' attachment points are fixed frames on their
mass. The link names are the odometry's child frames, so TF from robot_state_publisher and the
Odometry messages name the same frames. Geometry in m, rad, masses in kg.
"""

import math
from xml.sax.saxutils import quoteattr

from ..physics.drawing import BODY_HEIGHT_M, BODY_OVERHANG_M, point_on
from ..physics.roll_plane import geometry

SPRUNG_LINK = 'sprung_mass'
UNSPRUNG_LINK = 'unsprung_mass'
ROD_LINK = 'panhard_rod'
# The joints joint_states carries, in its order: every joint that moves.
JOINT_NAMES = ('sprung_lateral', 'sprung_vertical', 'sprung_roll', 'unsprung_lateral',
               'unsprung_vertical', 'unsprung_roll', 'panhard_rod_angle')
SLICE_LENGTH_M = 2.0   # the drawn depth (x) of the roll-plane slice
TYRE_WIDTH_M = 0.3
ROD_RADIUS_M = 0.02
TRAVEL_M = 100.0       # the prismatic joints' limits: far beyond any motion
MATERIALS = (
    '<material name="grey"><color rgba="0.6 0.6 0.65 0.5"/></material>',
    '<material name="black"><color rgba="0.1 0.1 0.1 1"/></material>',
    '<material name="steel"><color rgba="0.3 0.4 0.8 1"/></material>',
    '<material name="joint"><color rgba="0.9 0.5 0.1 1"/></material>',
)


def _v(*values) -> str:
    return ' '.join(f'{v:.12g}' for v in values)


def _origin(y=0.0, z=0.0, roll=0.0, x=0.0) -> str:
    return f'<origin xyz={quoteattr(_v(x, y, z))} rpy={quoteattr(_v(roll, 0.0, 0.0))}/>'


def _visual(shape: str, y=0.0, z=0.0, roll=0.0, colour='grey', x=0.0) -> str:
    return (f'<visual>{_origin(y, z, roll, x)}<geometry>{shape}</geometry>'
            f'<material name={quoteattr(colour)}/></visual>')


def _link(name, visuals=(), mass_kg=None, roll_inertia_kg_m2=None) -> str:
    inertial = ''
    if mass_kg is not None:
        # Only the roll inertia is the model's; the others are set equal so the tensor is valid.
        i = _v(roll_inertia_kg_m2)
        inertial = (f'<inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass_kg:.12g}"/>'
                    f'<inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/>'
                    '</inertial>')
    return f'<link name={quoteattr(name)}>{inertial}{"".join(visuals)}</link>'


def _joint(name, kind, parent, child, y=0.0, z=0.0, axis=None, x=0.0) -> str:
    limits = ''
    if kind == 'prismatic':
        limits = f'<limit lower="{-TRAVEL_M:g}" upper="{TRAVEL_M:g}" effort="0" velocity="100"/>'
    elif kind == 'revolute':
        limits = (f'<limit lower="{-math.pi:.12g}" upper="{math.pi:.12g}" effort="0" '
                  'velocity="100"/>')
    axis_tag = f'<axis xyz={quoteattr(_v(*axis))}/>' if axis else ''
    return (f'<joint name={quoteattr(name)} type="{kind}"><parent link={quoteattr(parent)}/>'
            f'<child link={quoteattr(child)}/>{_origin(y, z, x=x)}{axis_tag}{limits}</joint>')


def _closed(parts, imu) -> str:
    """Return the URDF's text: `parts`, the IMU's frame on the body (if any), the end tag."""
    if imu is not None:
        parts = parts + [
            _link(imu.frame_id, [_visual('<box size="0.08 0.08 0.04"/>', colour='joint')]),
            _joint(f'{imu.frame_id}_fixed', 'fixed', SPRUNG_LINK, imu.frame_id, imu.mount_y_m,
                   imu.mount_z_m, x=imu.mount_x_m),
        ]
    return '\n'.join(parts + ['</robot>']) + '\n'


def _planar_chain(root, prefix, link) -> list:
    """Return the three joints (lateral, vertical, roll) from the road frame to a mass's cg."""
    return [
        _link(f'{prefix}_lateral_slide'), _link(f'{prefix}_vertical_slide'),
        _joint(f'{prefix}_lateral', 'prismatic', root, f'{prefix}_lateral_slide', axis=(0, 1, 0)),
        _joint(f'{prefix}_vertical', 'prismatic', f'{prefix}_lateral_slide',
               f'{prefix}_vertical_slide', axis=(0, 0, 1)),
        _joint(f'{prefix}_roll', 'revolute', f'{prefix}_vertical_slide', link, axis=(1, 0, 0)),
    ]


def urdf(params, root_frame='road', imu=None) -> str:
    """
    Return the URDF (XML text) of a vehicle's roll plane, rooted at `root_frame`.

    `imu` (engine.imu.ImuSettings, optional) adds its frame, fixed to the sprung mass at its
    mounting point.
    """
    g = geometry(params)
    cg_s, cg_u = g.sprung_cg, g.unsprung_cg

    def from_body(point):
        return point[0] - cg_s[0], point[1] - cg_s[1]

    def from_axle(point):
        return point[0] - cg_u[0], point[1] - cg_u[1]

    b, r0 = params.half_tyre_track_m, params.unsprung_cg_height_m
    base_z = -params.sprung_cg_above_base_m   # the spring tops, from the sprung cg
    half_width = b + BODY_OVERHANG_M
    box = f'<box size={quoteattr(_v(SLICE_LENGTH_M, 2 * half_width, BODY_HEIGHT_M))}/>'
    axle_bar = f'<box size={quoteattr(_v(0.15, 2 * b, 0.15))}/>'
    tyre = f'<cylinder radius="{r0:.12g}" length="{TYRE_WIDTH_M:g}"/>'
    rod_bar = f'<cylinder radius="{ROD_RADIUS_M:g}" length="{params.rod_length_m:.12g}"/>'
    dot = '<sphere radius="0.03"/>'
    parts = [
        '<?xml version="1.0"?>',
        '<robot name="panhard_ros_roll_plane">',
        *MATERIALS,
        _link(root_frame),
        *_planar_chain(root_frame, 'sprung', SPRUNG_LINK),
        _link(SPRUNG_LINK, [_visual(box, z=base_z + 0.5 * BODY_HEIGHT_M)],
              params.sprung_mass_kg, params.sprung_roll_inertia_kg_m2),
        *_planar_chain(root_frame, 'unsprung', UNSPRUNG_LINK),
        _link(UNSPRUNG_LINK, [_visual(axle_bar, colour='steel')], params.unsprung_mass_kg,
              params.unsprung_roll_inertia_kg_m2),
        _link(ROD_LINK, [_visual(rod_bar, y=0.5 * params.rod_length_m, roll=-0.5 * math.pi,
                                 colour='steel')]),
        _joint('panhard_rod_angle', 'revolute', UNSPRUNG_LINK, ROD_LINK,
               *from_axle(g.rod_axle_joint), axis=(1, 0, 0)),
        _link('panhard_rod_body_joint', [_visual(dot, colour='joint')]),
        _joint('panhard_rod_body_joint_fixed', 'fixed', SPRUNG_LINK, 'panhard_rod_body_joint',
               *from_body(g.rod_body_joint)),
    ]
    for side, sign in (('left', 1.0), ('right', -1.0)):
        y_tyre, y_spring = sign * b, sign * params.half_spring_track_m
        parts += [
            _link(f'wheel_{side}', [_visual(tyre, roll=-0.5 * math.pi, colour='black')]),
            _joint(f'wheel_{side}_fixed', 'fixed', UNSPRUNG_LINK, f'wheel_{side}', y_tyre, 0.0),
            _link(f'spring_{side}_top', [_visual(dot, colour='joint')]),
            _joint(f'spring_{side}_top_fixed', 'fixed', SPRUNG_LINK, f'spring_{side}_top',
                   y_spring - cg_s[0], base_z),
            _link(f'spring_{side}_bottom', [_visual(dot, colour='joint')]),
            _joint(f'spring_{side}_bottom_fixed', 'fixed', UNSPRUNG_LINK,
                   f'spring_{side}_bottom', y_spring - cg_u[0], r0 - cg_u[1]),
        ]
    return _closed(parts, imu)


def joint_positions(g, y) -> tuple:
    """
    Return the JOINT_NAMES' values for the named outputs `y` (as `SimulationSession.outputs`).

    `g` is the model's `geometry` (its points at rest). The masses' joints are their cg
    positions (m) and rolls (rad) in the road frame; the rod's is the direction of E -> S less
    the axle's roll.
    """
    e = point_on(g, y, 'unsprung', g.rod_axle_joint)
    s = point_on(g, y, 'sprung', g.rod_body_joint)
    rod = math.atan2(s[1] - e[1], s[0] - e[0]) - y['unsprung_roll_rad']
    rod = math.remainder(rod, 2 * math.pi)
    return (y['sprung_y_m'], y['sprung_z_m'], y['sprung_roll_rad'], y['unsprung_y_m'],
            y['unsprung_z_m'], y['unsprung_roll_rad'], rod)


def full_vehicle_joint_names(vehicle) -> tuple:
    """Return a full vehicle's moving joints, in joint_states' order (`full_vehicle_urdf`)."""
    names = ['sprung_lateral', 'sprung_vertical']
    if len(vehicle.axles) >= 2:
        names.append('sprung_pitch')
    names.append('sprung_roll')
    for axle in vehicle.axle_names:
        names += [f'{axle}_lateral', f'{axle}_vertical', f'{axle}_roll']
    return tuple(names + [f'{b}_beam_pitch' for b in vehicle.bogie_names])


def full_vehicle_urdf(model, root_frame='road', imu=None) -> str:
    """
    Return the URDF (XML text) of a full vehicle (`physics.full_vehicle.FullVehicleModel`).

    The body (`sprung_mass`, at the laden cg) hangs from the road frame by a lateral and a
    vertical prismatic joint, then its pitch about +y and its roll about +x (the attitude
    Ry(pitch) Rx(roll) of `engine.imu.body_reading`); each axle (`<axle>_axle`, at its cg) by
    its own lateral, vertical and roll joints from its place under the body; a bogie's beam
    (`<bogie>_beam`) turns about +y at its pivot on the body, its joint the beam's pitch less the
    body's. The wheels (`<axle>_wheel_<side>`) are fixed frames on their axle, the IMU's on the
    body. Geometry in m, rad, masses in kg.
    """
    vehicle, body = model.vehicle, model.body
    xc, yc, zc = body.cg_m
    parts = [
        '<?xml version="1.0"?>',
        '<robot name="panhard_ros_full_vehicle">',
        *MATERIALS,
        _link(root_frame),
        _link('sprung_lateral_slide'), _link('sprung_vertical_slide'),
        _joint('sprung_lateral', 'prismatic', root_frame, 'sprung_lateral_slide',
               axis=(0, 1, 0), x=xc),
        _joint('sprung_vertical', 'prismatic', 'sprung_lateral_slide', 'sprung_vertical_slide',
               axis=(0, 0, 1)),
    ]
    length = vehicle.wheelbase_m + 2 * BODY_OVERHANG_M if len(vehicle.axles) > 1 else \
        SLICE_LENGTH_M
    width = 2 * (max(a.half_tyre_track_m for a in vehicle.axles) + BODY_OVERHANG_M)
    box = f'<box size={quoteattr(_v(length, width, BODY_HEIGHT_M))}/>'
    body_x = 0.5 * (vehicle.axles[0].x_m + vehicle.axles[-1].x_m) - xc
    parent = 'sprung_vertical_slide'
    if len(vehicle.axles) >= 2:
        parts += [_link('sprung_pitch_frame'),
                  _joint('sprung_pitch', 'revolute', parent, 'sprung_pitch_frame',
                         axis=(0, 1, 0))]
        parent = 'sprung_pitch_frame'
    inertia = body.inertia_kg_m2
    parts += [
        _joint('sprung_roll', 'revolute', parent, SPRUNG_LINK, axis=(1, 0, 0)),
        f'<link name="{SPRUNG_LINK}"><inertial><origin xyz="0 0 0" rpy="0 0 0"/>'
        f'<mass value="{body.mass_kg:.12g}"/><inertia ixx="{inertia[0, 0]:.12g}" '
        f'ixy="{inertia[0, 1]:.12g}" ixz="0" iyy="{inertia[1, 1]:.12g}" iyz="0" '
        f'izz="{inertia[0, 0] + inertia[1, 1]:.12g}"/></inertial>'
        f'{_visual(box, -yc, 0.0, x=body_x)}</link>',
    ]
    for name, axle in zip(vehicle.axle_names, vehicle.axles):
        b, r0 = axle.half_tyre_track_m, axle.unsprung_cg_height_m
        tyre = f'<cylinder radius="{r0:.12g}" length="{TYRE_WIDTH_M:g}"/>'
        bar = f'<box size={quoteattr(_v(0.15, 2 * b, 0.15))}/>'
        link = f'{name}_axle'
        parts += [
            _link(f'{name}_lateral_slide'), _link(f'{name}_vertical_slide'),
            _joint(f'{name}_lateral', 'prismatic', root_frame, f'{name}_lateral_slide',
                   axis=(0, 1, 0), x=axle.x_m),
            _joint(f'{name}_vertical', 'prismatic', f'{name}_lateral_slide',
                   f'{name}_vertical_slide', axis=(0, 0, 1)),
            _joint(f'{name}_roll', 'revolute', f'{name}_vertical_slide', link, axis=(1, 0, 0)),
            _link(link, [_visual(bar, colour='steel')], axle.unsprung_mass_kg,
                  axle.unsprung_roll_inertia_kg_m2),
        ]
        for side, sign in (('left', 1.0), ('right', -1.0)):
            parts += [
                _link(f'{name}_wheel_{side}', [_visual(tyre, roll=-0.5 * math.pi,
                                                       colour='black')]),
                _joint(f'{name}_wheel_{side}_fixed', 'fixed', link, f'{name}_wheel_{side}',
                       sign * b, 0.0),
            ]
    for name, bogie in zip(vehicle.bogie_names, vehicle.bogies):
        front, rear = (vehicle.axle[a].x_m for a in bogie.axles)
        beam = f'<box size={quoteattr(_v(front - rear, 0.1, 0.1))}/>'
        pivot_z = min(vehicle.axle[a].unsprung_cg_height_m for a in bogie.axles) - zc
        parts += [
            _link(f'{name}_beam', [_visual(beam, x=0.5 * (front + rear) - bogie.pivot_x_m,
                                           colour='steel')]),
            _joint(f'{name}_beam_pitch', 'revolute', SPRUNG_LINK, f'{name}_beam', -yc, pivot_z,
                   axis=(0, 1, 0), x=bogie.pivot_x_m - xc),
        ]
    return _closed(parts, imu)


def full_vehicle_joint_positions(vehicle, y) -> tuple:
    """
    Return `full_vehicle_joint_names`' values for a full vehicle's named outputs `y`.

    The body's and each axle's cg positions (m) and angles (rad) in the road frame (the
    prismatic joints' values: their origins are at x only), a beam's pitch relative to the
    body's.
    """
    values = [y['sprung_y_m'], y['sprung_z_m']]
    pitch = y.get('sprung_pitch_rad', 0.0)
    if len(vehicle.axles) >= 2:
        values.append(pitch)
    values.append(y['sprung_roll_rad'])
    for axle in vehicle.axle_names:
        values += [y[f'{axle}_y_m'], y[f'{axle}_z_m'], y[f'{axle}_roll_rad']]
    return tuple(values + [y[f'{b}_pitch_rad'] - pitch for b in vehicle.bogie_names])
