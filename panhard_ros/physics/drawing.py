"""
The roll plane drawn at a state: the bodies, springs, rod and road as (y, z) polylines.

Points of each body move with it (its cg's displacement and its roll about the cg); the road
is the input elevation under each tyre. The node turns the drawing into a MarkerArray; a plot
can draw it as it is. Road frame, m.
"""

import functools
import math

import numpy as np

BODY_HEIGHT_M = 1.8    # the drawn body box: from 0.9 m below to 0.9 m above its centre
BODY_OVERHANG_M = 0.2  # beyond the tyres, each side
ROAD_MARGIN_M = 0.4    # road drawn beyond the tyres, each side


def rolled_rectangle(centre_y, centre_z, roll, half_width, below, above):
    """Return a rectangle rolled about (centre_y, centre_z) as closed (y, z) points."""
    c, s = math.cos(roll), math.sin(roll)
    corners = [(-half_width, -below), (half_width, -below), (half_width, above),
               (-half_width, above), (-half_width, -below)]
    return [(centre_y + c * dy - s * dz, centre_z + s * dy + c * dz) for dy, dz in corners]


def point_on(geometry, y, body, point):
    """
    Return where a point fixed to a body is, at the named outputs `y`, in the road frame (m).

    `body` is 'sprung' or 'unsprung'; `point` is (y, z) at rest, as in the model's `geometry`.
    """
    rest = geometry.sprung_cg if body == 'sprung' else geometry.unsprung_cg
    return body_point(y, body, (point[0] - rest[0], point[1] - rest[1]))


def body_point(y, body, offset_m):
    """
    Return (y, z) in the road frame of the point `offset_m` (y, z) from a body's cg, body axes.

    `y` holds the named outputs (scalars, or arrays over a run: the points over it); `body` is
    the prefix of its outputs: 'sprung' or 'unsprung', or a full vehicle's axle. The body's cg
    plus the offset turned by the body's roll.
    """
    roll = y[f'{body}_roll_rad']
    dy, dz = offset_m
    if np.ndim(roll):
        c, s = np.cos(roll), np.sin(roll)
    else:   # one state (the node's, every tick): libm's, as math gives it
        c, s = math.cos(roll), math.sin(roll)
    return (y[f'{body}_y_m'] + c * dy - s * dz, y[f'{body}_z_m'] + s * dy + c * dz)


def roll_plane_drawing(model, y, u):
    """
    Return {'body', 'axle', 'springs' (two lines), 'rod', 'road', 'roll_centre'} at a state.

    `y` are the model's named outputs (with `roll_centre_y_m` / `roll_centre_z_m`, as
    `SimulationSession.outputs` gives them), `u` the input vector (road elevations first).
    """
    p, g = model.params, model.geometry

    on = functools.partial(point_on, g, y)
    base = spring_ends(model, 1.0)[1][1]   # the spring tops on the body
    half = 0.5 * BODY_HEIGHT_M
    body = rolled_rectangle(*on('sprung', (g.sprung_cg[0], base + half)), y['sprung_roll_rad'],
                            p.half_tyre_track_m + BODY_OVERHANG_M, half, half)
    r0, b = p.unsprung_cg_height_m, p.half_tyre_track_m
    axle = [on('unsprung', (-b, 0.0)), on('unsprung', (-b, r0)), on('unsprung', (b, r0)),
            on('unsprung', (b, 0.0))]
    springs = [[on('unsprung', bottom), on('sprung', top)]
               for bottom, top in (spring_ends(model, sign) for sign in (1.0, -1.0))]
    rod = [on('unsprung', g.rod_axle_joint), on('sprung', g.rod_body_joint)]
    w = b + ROAD_MARGIN_M
    road = [(-w, u[1]), (-b, u[1]), (b, u[0]), (w, u[0])]
    return {'body': body, 'axle': axle, 'springs': springs, 'rod': rod, 'road': road,
            'roll_centre': (y['roll_centre_y_m'], y['roll_centre_z_m'])}


def spring_ends(model, sign: float):
    """Return a spring's (bottom on the axle, top on the body) at rest; sign +1 left, -1 right."""
    p, g = model.params, model.geometry
    base = g.sprung_cg[1] - p.sprung_cg_above_base_m   # the spring tops on the body
    y = sign * p.half_spring_track_m
    return (y, p.unsprung_cg_height_m), (y, base)


def spring_compressions(model, y):
    """
    Return (left, right) spring compressions from rest at the named outputs `y`, m.

    What a suspension's height sensors read: the rest length less the distance between the
    spring's ends, placed with the bodies.
    """
    g = model.geometry
    compressions = []
    for sign in (1.0, -1.0):
        bottom, top = spring_ends(model, sign)
        rest = top[1] - bottom[1]
        a, b = point_on(g, y, 'unsprung', bottom), point_on(g, y, 'sprung', top)
        hypot = np.hypot if np.ndim(a[0]) else math.hypot
        compressions.append(rest - hypot(b[0] - a[0], b[1] - a[1]))
    return tuple(compressions)
