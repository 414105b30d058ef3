"""Free vibration against Table 4.1 and the spring-rate sensitivity of section 4.5."""

import numpy as np
from panhard_ros.analysis import thesis
from panhard_ros.analysis.modal import modes
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import RollPlaneModel
import pytest

BUS = VehicleParameters()
ORDER = list(thesis.TABLE_4_1_HZ)


@pytest.mark.parametrize('dof,column', [(9, 0), (5, 1)])
def test_table_4_1_within_3_percent(dof, column):
    low = modes(RollPlaneModel(BUS, ModelOptions(dof=dof)))[:5]
    assert [m.dominant_motion for m in low] == ORDER
    for mode, name in zip(low, ORDER):
        assert mode.damped_frequency_hz == pytest.approx(
            thesis.TABLE_4_1_HZ[name][column], rel=0.03
        )


def test_5_and_9_dof_models_agree_within_1_5_percent():
    five = modes(RollPlaneModel(BUS, ModelOptions(dof=5)))[:5]
    nine = modes(RollPlaneModel(BUS, ModelOptions(dof=9)))[:5]
    for a, b in zip(five, nine):
        assert b.damped_frequency_hz == pytest.approx(a.damped_frequency_hz, rel=0.015)
        assert a.damping_ratio == pytest.approx(b.damping_ratio, abs=0.01)


def test_rod_modes_of_the_9_dof_model_lie_far_above():
    high = modes(RollPlaneModel(BUS, ModelOptions(dof=9)))[5:]
    assert len(high) == 4
    assert min(m.damped_frequency_hz for m in high) > 40.0


@pytest.mark.parametrize('spring_rate', sorted(thesis.ROLL_FREQUENCY_VS_SPRING_RATE_HZ))
def test_roll_frequency_against_spring_rate_within_3_percent(spring_rate):
    m = RollPlaneModel(BUS.with_values(spring_rate_n_per_m=spring_rate))
    roll = next(x for x in modes(m) if x.dominant_motion == 'sprung_roll')
    assert roll.damped_frequency_hz == pytest.approx(
        thesis.ROLL_FREQUENCY_VS_SPRING_RATE_HZ[spring_rate], rel=0.03
    )


def test_eigenvalues_are_those_of_the_second_order_system():
    m = RollPlaneModel(BUS)
    for mode in modes(m):
        w = 2 * np.pi * mode.undamped_frequency_hz
        lam = -mode.damping_ratio * w + 1j * 2 * np.pi * mode.damped_frequency_hz
        residual = (lam**2 * m.mass + lam * m.damping + m.stiffness) @ mode.shape
        assert np.linalg.norm(residual) < 1e-6 * np.linalg.norm(m.stiffness @ mode.shape)
