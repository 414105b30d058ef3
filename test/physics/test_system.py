"""model.system: the roll-plane model as one labelled linear system."""

import numpy as np
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import full_inputs, INPUT_NAMES, RollPlaneModel
from panhard_ros.physics.stepping import discrete_model
from panhard_ros.physics.system import LinearSystem
import pytest


@pytest.mark.parametrize('dof', [5, 9])
def test_the_model_system_is_labelled_and_evaluates_its_outputs(dof):
    model = RollPlaneModel(VehicleParameters(), ModelOptions(dof=dof))
    system = model.system
    assert system.n_states == model.n_states == 2 * len(model.coordinate_names)
    assert system.state_names[:len(model.coordinate_names)] == model.coordinate_names
    assert system.input_names == INPUT_NAMES
    u = full_inputs([0.01, -0.004, 0.1, -0.05, 2.0])
    x = model.static_state(u)
    y = system.output(x, u)
    assert y.shape == (len(system.output_names),)
    np.testing.assert_array_equal(system.output_of(np.concatenate([x, u])),
                                  system.cd @ np.concatenate([x, u]) + system.e)
    np.testing.assert_allclose(system.output_of(np.concatenate([x, u])), y, rtol=1e-13,
                               atol=1e-9)
    rows = system.output(np.vstack([x, x]), np.vstack([u, u]), ('tyre_left', 'sprung_roll_rad'))
    np.testing.assert_allclose(rows[1], [y[system.index('tyre_left')],
                                         y[system.index('sprung_roll_rad')]])
    np.testing.assert_array_equal(system.discretize(0.001).ad, discrete_model(model, 0.001).ad)


def test_shapes_are_checked_against_the_names():
    with pytest.raises(ValueError, match='b has shape'):
        LinearSystem(np.eye(2), np.zeros((2, 2)), np.zeros(2), np.zeros((1, 2)),
                     np.zeros((1, 1)), np.zeros(1), ('x1', 'x2'), ('u',), ('y',))
