"""physics.drawing: the roll plane drawn at a state moves with the bodies."""

import math

import numpy as np
from panhard_ros.engine.acceptance import InputLimits
from panhard_ros.engine.session import build_model, SimulationSession
from panhard_ros.physics.drawing import roll_plane_drawing
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters


def session_at(a_y=0.0, road=(0.0, 0.0)):
    built = build_model(VehicleParameters(), ModelOptions(), 0.001, 'foh', 20.0)
    session = SimulationSession(built, InputLimits())
    u = np.array([road[0], road[1], 0.0, 0.0, a_y])
    session.sim.stepper.reset(built.model.static_state(u), u)
    return session


def test_at_rest_the_springs_stand_upright_and_the_rod_is_at_its_joints():
    session = session_at()
    y = session.outputs()
    drawing = roll_plane_drawing(session.model, y, session.sim.stepper.u)
    for bottom, top in drawing['springs']:
        assert math.isclose(bottom[0], top[0], abs_tol=1e-12) and top[1] > bottom[1]
    g = session.model.geometry
    np.testing.assert_allclose(drawing['rod'], [g.rod_axle_joint, g.rod_body_joint], atol=1e-9)
    assert [z for _, z in drawing['road']] == [0.0] * 4
    assert len(drawing['body']) == 5 and drawing['body'][0] == drawing['body'][-1]
    assert drawing['roll_centre'] == (y['roll_centre_y_m'], y['roll_centre_z_m'])


def test_the_body_rolls_with_the_sprung_mass():
    session = session_at(a_y=3.0, road=(0.01, -0.01))
    y = session.outputs()
    drawing = roll_plane_drawing(session.model, y, session.sim.stepper.u)
    (y0, z0), (y1, z1) = drawing['body'][0], drawing['body'][1]   # the bottom edge
    assert y['sprung_roll_rad'] > 0.01
    assert math.isclose(math.atan2(z1 - z0, y1 - y0), y['sprung_roll_rad'], rel_tol=1e-9)
    # REP 103: the right track (-y) first, the left one (+y) last.
    assert drawing['road'][0][1] == -0.01 and drawing['road'][-1][1] == 0.01
