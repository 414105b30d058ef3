"""control.roll_lqr: the example controller's design, its estimate, and the loop it closes."""

import numpy as np
from panhard_ros.control.closed_loop import run
from panhard_ros.control.roll_lqr import RollController
from panhard_ros.model.parameters import ModelOptions, VehicleParameters
from panhard_ros.model.roll_plane import (
    ANTI_ROLL_MOMENT,
    LATERAL_ACCELERATION,
    N_INPUTS,
    RollPlaneModel,
)
from panhard_ros.model.simulate import discrete_model, Stepper
import pytest

BUS = VehicleParameters()


@pytest.fixture(scope='module')
def controller():
    return RollController(BUS, 0.01, 0.02, 60000.0)


def test_the_design_is_stable_and_opposes_the_roll(controller):
    assert np.abs(controller.closed_loop_eigenvalues).max() < 1.0
    observer = controller.a_d - controller.kalman_gain @ controller.c @ controller.a_d
    assert np.abs(np.linalg.eigvals(observer)).max() < 1.0
    roll = controller.model.coordinate_names.index('sprung_roll_rad')
    assert controller.gain[0, roll] > 0.0   # moment = -K x: a roll to the left, a moment right


def test_the_estimate_follows_the_linear_vehicle_from_its_sensors_alone(controller):
    """Exact sensor readings of the design model in a steady turn: the state and a_y come out."""
    model = RollPlaneModel(BUS, ModelOptions(dof=5, overturning_moment=True))
    stepper = Stepper(discrete_model(model, 0.01, 'zoh'), model.static_state())
    u = np.zeros(N_INPUTS)
    u[LATERAL_ACCELERATION] = 2.0
    controller.reset()
    for _ in range(1500):
        z = np.concatenate([stepper.x, [0.0, u[LATERAL_ACCELERATION]]])
        measurement = controller.c @ z
        moment = controller.command(measurement)
        u[ANTI_ROLL_MOMENT] = 0.0   # open loop: the estimate alone is under test
        stepper.step(u)
        controller.last_command_n_m = 0.0
    z = np.concatenate([stepper.x, [0.0, 2.0]])
    assert controller.estimate[-1] == pytest.approx(2.0, rel=1e-3)
    np.testing.assert_allclose(controller.estimate[:-2], z[:-2], atol=1e-4 * np.abs(z).max())
    assert moment < 0.0   # it would lean against the turn's roll


@pytest.mark.parametrize('scenario', ['lane_change', 'random_road'])
def test_the_controller_in_the_loop_takes_the_roll_out_within_its_limit(scenario):
    passive = run(BUS, scenario, 6.0, False)
    active = run(BUS, scenario, 6.0, True)
    assert active.peak_roll_deg < 0.7 * passive.peak_roll_deg
    assert active.rms_roll_deg < 0.7 * passive.rms_roll_deg
    assert active.iso2631_lateral_wd_rms_m_per_s2 < passive.iso2631_lateral_wd_rms_m_per_s2
    assert 0.0 < active.peak_moment_kn_m <= 60.0 and passive.peak_moment_kn_m == 0.0
    if scenario == 'lane_change':
        assert active.peak_abs_ltr < passive.peak_abs_ltr
    assert run(BUS, scenario, 6.0, True) == active   # deterministic
