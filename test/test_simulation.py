"""The Python API's offline runs: load_vehicle, simulate and the Run it returns."""

import doctest

import numpy as np
import panhard_ros
from panhard_ros import run as run_module
from panhard_ros import simulation
from panhard_ros.control.closed_loop import simulate as closed_loop_simulate
from panhard_ros.excitation.scenarios import ExcitationSource, ScenarioSettings
from panhard_ros.physics.nonlinear import NonlinearRollPlaneModel, run_record
from panhard_ros.physics.parameters import ModelOptions, ParameterError
from panhard_ros.physics.roll_plane import INPUT_NAMES, RollPlaneModel
from panhard_ros.physics.stepping import simulate as modal_simulate
import pytest

DT = 1e-3


@pytest.fixture(scope='module')
def bus():
    return panhard_ros.load_vehicle('highway_bus')


def lane_change(duration_s):
    source = ExcitationSource(ScenarioSettings(scenario='lane_change', duration_s=duration_s))
    return source.model_inputs(duration_s, DT)


def test_load_vehicle_by_name_or_path_and_refuses_others(bus, tmp_path):
    assert bus.name == 'highway_bus' and bus.parameters.sprung_mass_kg > 1e4
    truck = panhard_ros.load_vehicle('heavy_truck.yaml')
    assert truck.parameters.sprung_mass_kg != bus.parameters.sprung_mass_kg
    path = tmp_path / 'mine.yaml'
    path.write_text('vehicle: {sprung_mass_kg: 9000.0}\nmodel: {dof: 9}\n')
    mine = panhard_ros.load_vehicle(path)
    assert mine.parameters.sprung_mass_kg == 9000.0 and mine.options.dof == 9
    with pytest.raises(FileNotFoundError, match='highway_bus'):
        panhard_ros.load_vehicle('no_such_bus')
    path.write_text('vehicle: {sprung_mass_kg: -1.0}\n')
    with pytest.raises(ParameterError, match='sprung_mass_kg'):
        panhard_ros.load_vehicle(path)


@pytest.mark.parametrize('dof', [5, 9])
def test_the_linear_run_is_todays_modal_filter_to_the_bit(bus, dof):
    grid, u = lane_change(3.0)
    options = ModelOptions(dof=dof)
    run = panhard_ros.simulate(bus, 'lane_change', model=options, duration_s=3.0)
    np.testing.assert_array_equal(run.time_s, grid)
    reference = modal_simulate(RollPlaneModel(bus.parameters, options), u, DT)
    assert run.states.tobytes() == reference.tobytes()
    assert run.state_names == RollPlaneModel(bus.parameters, options).system.state_names


def test_the_nonlinear_run_is_todays_record_runner_to_the_bit(bus):
    grid, u = lane_change(3.0)
    run = panhard_ros.simulate(bus, 'lane_change', model='nonlinear', duration_s=3.0)
    x, counts = run_record(NonlinearRollPlaneModel(bus.parameters), u, DT)
    assert run.states.tobytes() == x.tobytes() and run.events == counts
    assert run.kind == 'nonlinear'


def test_method_rk4_steps_the_nonlinear_models_by_rk4(bus, truck):
    grid, u = lane_change(3.0)
    run = panhard_ros.simulate(bus, 'lane_change', model='nonlinear', duration_s=3.0,
                               method='rk4')
    x, counts = run_record(NonlinearRollPlaneModel(bus.parameters), u, DT, method='rk4')
    assert run.states.tobytes() == x.tobytes() and run.events == counts
    accurate = panhard_ros.simulate(bus, 'lane_change', model='nonlinear', duration_s=3.0)
    roll = run['sprung_roll_rad']
    assert 0.0 < np.abs(roll - accurate['sprung_roll_rad']).max() <= 1e-6 * np.ptp(roll)
    full = panhard_ros.simulate(truck, 'lane_change', model='nonlinear', duration_s=1.0,
                                method='rk4')
    assert full.model.discrete.method == 'rk4'
    # A linear model steps exactly whichever; a method by another name is refused, named.
    linear = panhard_ros.simulate(bus, 'lane_change', duration_s=1.0, method='rk4')
    assert linear.states.tobytes() == panhard_ros.simulate(bus, 'lane_change',
                                                           duration_s=1.0).states.tobytes()
    with pytest.raises(ValueError, match="integration.method = 'euler': one of dop853, rk4"):
        panhard_ros.simulate(bus, 'lane_change', model='nonlinear', duration_s=1.0,
                             method='euler')


def test_the_closed_loop_is_todays_closed_loop_to_the_bit(bus):
    source = ExcitationSource(ScenarioSettings(scenario='lane_change', duration_s=3.0))
    reference = closed_loop_simulate(bus.parameters, source, 3.0, True)
    run = panhard_ros.simulate(bus, 'lane_change', model='nonlinear', duration_s=3.0,
                               controller='roll_lqr')
    assert run.states[1:].tobytes() == reference.states.tobytes()
    np.testing.assert_array_equal(run['anti_roll_moment_n_m'][1:], reference.moment_n_m)
    passive = panhard_ros.simulate(bus, 'lane_change', model='nonlinear', duration_s=3.0)
    assert run.figures()['sprung_roll_peak_deg'] < 0.5 * passive.figures()['sprung_roll_peak_deg']


def test_a_controller_object_closes_the_loop(bus):
    class Hold:
        period_s = 0.01

        def __init__(self):
            self.calls = 0

        def command(self, measurements):
            self.calls += 1
            assert len(measurements) == 5
            return 20e3

    hold = Hold()
    run = panhard_ros.simulate(bus, 'lane_change', duration_s=1.0, controller=hold,
                               actuators={'actuator.anti_roll_time_constant_s': 0.02})
    assert hold.calls == 100
    assert run['anti_roll_moment_n_m'][-1] == pytest.approx(20e3, rel=1e-6)


def test_an_input_record_runs_as_given_and_bad_ones_are_named(bus):
    u = np.zeros((1001, 5))
    u[:, 4] = 0.3 * 9.80665
    run = panhard_ros.simulate(bus.parameters, u)
    assert len(run) == 1001 and run.time_s[-1] == pytest.approx(1.0)
    assert run['lateral_acceleration_m_per_s2'][0] == pytest.approx(0.3 * 9.80665)
    with pytest.raises(ValueError, match=r'shape \(10, 3\)'):
        panhard_ros.simulate(bus, np.zeros((10, 3)))
    with pytest.raises(ValueError, match='duration_s'):
        panhard_ros.simulate(bus, 'lane_change')
    with pytest.raises(ValueError, match="scenario 'nope'"):
        panhard_ros.simulate(bus, 'nope', duration_s=1.0)
    with pytest.raises(ParameterError, match="model = 'quadratic'"):
        panhard_ros.simulate(bus, u, model='quadratic')
    with pytest.raises(ValueError, match='actuators'):
        panhard_ros.simulate(bus, u, actuators={})


def test_the_run_has_every_output_labelled_and_consistent(bus):
    run = panhard_ros.simulate(bus, 'lane_change', duration_s=2.0, imu_mount_m=(0, 0, 0))
    assert set(run_module.DERIVED_OUTPUTS) <= set(run.output_names)
    assert run.input_names == INPUT_NAMES
    # At rest, on a level road: the IMU reads +g up and the LTR is zero.
    g = bus.parameters.gravity_m_per_s2
    assert run['imu_specific_force_z_m_per_s2'][0] == pytest.approx(g, rel=1e-9)
    assert run['load_transfer_ratio'][0] == pytest.approx(0.0, abs=1e-12)
    ltr = run['load_transfer_ratio']
    np.testing.assert_allclose(ltr, (run['tyre_right'] - run['tyre_left'])
                               / (run['tyre_right'] + run['tyre_left']))
    assert run.outputs().shape == (len(run), len(run.output_names))
    frame = run.to_pandas(['sprung_roll_rad', 'road_left_m'])
    assert list(frame.columns) == ['sprung_roll_rad', 'road_left_m']
    assert frame.index.name == 'time_s' and len(frame) == len(run)
    with pytest.raises(KeyError, match='sprung_pitch'):
        run['sprung_pitch']
    figures = run.figures()
    assert figures['sprung_roll_peak_deg'] == pytest.approx(
        np.degrees(np.abs(run['sprung_roll_rad']).max()))


def test_plot_uses_the_object_api_and_leaves_the_backend(bus):
    import matplotlib
    backend = matplotlib.get_backend()
    fig = panhard_ros.simulate(bus, 'lane_change', duration_s=1.0).plot()
    assert len(fig.axes) == 3 and fig.axes[0].get_ylabel() == 'sprung_roll_deg'
    assert matplotlib.get_backend() == backend


def test_the_docstring_examples_run():
    for module in (simulation, run_module):
        failed, _ = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert failed == 0, module.__name__


@pytest.fixture(scope='module')
def truck():
    return panhard_ros.load_vehicle('three_axle_truck_load_b')


def test_a_full_vehicle_loads_by_name(truck):
    from panhard_ros.physics.full_vehicle_parameters import FullVehicleParameters
    assert isinstance(truck.parameters, FullVehicleParameters)
    assert truck.name == 'three_axle_truck_load_b' and truck.parameters.payload_names == (
        'ma', 'mb')


def test_a_full_vehicle_run_is_the_modal_filter_over_the_delayed_tracks_to_the_bit(truck):
    from panhard_ros.excitation.wheelbase import wheel_inputs
    from panhard_ros.physics.full_vehicle import FullVehicleModel
    from panhard_ros.physics.stepping import ModalFilter
    run = panhard_ros.simulate(truck, 'lane_change_rough_road', duration_s=3.0,
                               speed_m_per_s=15.0)
    assert isinstance(run, run_module.FullVehicleRun)
    grid, u5 = ExcitationSource(ScenarioSettings(
        scenario='lane_change_rough_road', duration_s=3.0)).model_inputs(3.0, DT)
    u = wheel_inputs(truck.parameters, grid, u5[:, 0], u5[:, 1], 15.0, u5[:, 4],
                     left_rate_m_per_s=u5[:, 2], right_rate_m_per_s=u5[:, 3])
    model = FullVehicleModel(truck.parameters)
    x = ModalFilter(model.system.discretize(DT)).run(model.static_state(u[0]), u)
    assert np.array_equal(run.states, x) and np.array_equal(run.inputs, u)
    # The rear axles meet the road (6.848 m behind the front at 15 m/s) 0.457 s later.
    delay = int(np.flatnonzero(run['road_rear2_left_m'])[0] - np.flatnonzero(
        run['road_front_left_m'])[0])
    assert delay == pytest.approx(6.848 / 15.0 / DT, abs=1.0)


def test_a_seeds_pattern_puts_the_pothole_under_its_wheels_at_once(truck):
    settings = ScenarioSettings(scenario='pothole', pothole_wheels='III', duration_s=2.0,
                                pothole_length_m=1.0)
    run = panhard_ros.simulate(truck, settings, duration_s=2.0)
    dip = ExcitationSource(settings).samples(0, 1).left_m   # (level at t = 0)
    assert dip[0] == 0.0
    for wheel in ('rear1_left', 'rear1_right', 'rear2_left', 'rear2_right'):
        assert run[f'road_{wheel}_m'].min() == pytest.approx(-0.025, rel=0.01), wheel
        assert np.array_equal(run[f'road_{wheel}_m'], run['road_rear1_left_m'])
    assert not run['road_front_left_m'].any() and not run['road_front_right_m'].any()
    assert run['road_rate_rear2_right_m_per_s'].min() < 0 < run[
        'road_rate_rear2_right_m_per_s'].max()


def test_a_full_vehicle_run_has_its_axles_and_wheels_labelled(truck):
    from panhard_ros.physics.full_vehicle import input_names
    u = np.zeros((501, len(input_names(truck.parameters))))
    u[:, 0] = -0.02 * np.sin(np.linspace(0, np.pi, 501))   # the front left wheel dips
    run = panhard_ros.simulate(truck, u)
    assert run.input_names[0] == 'road_front_left_m'
    table = run.to_pandas(['front_tyre_left', 'front_load_transfer_ratio',
                           'load_transfer_ratio', 'front_left_in_contact'])
    assert list(table.columns) == ['front_tyre_left', 'front_load_transfer_ratio',
                                   'load_transfer_ratio', 'front_left_in_contact']
    # The whole vehicle's LTR is its right tyres' against its left ones'.
    left = sum(run[f'{a}_tyre_left'] for a in ('front', 'rear1', 'rear2'))
    right = sum(run[f'{a}_tyre_right'] for a in ('front', 'rear1', 'rear2'))
    assert run['load_transfer_ratio'] == pytest.approx((right - left) / (right + left))
    figures = run.figures()
    assert figures['min_tyre_force_front_left_n'] == run['front_tyre_left'].min()
    assert figures['tyre_lift_offs_front_left'] == 0
    assert figures['front_peak_abs_load_transfer_ratio'] == np.abs(
        run['front_load_transfer_ratio']).max()

    def swing(axle):   # its LTR's largest change from rest: the dipping wheel's axle most
        ltr = run[f'{axle}_load_transfer_ratio']
        return np.abs(ltr - ltr[0]).max()
    assert swing('front') > swing('rear1') > 0.0
    fig = run.plot()
    assert fig.axes[1].get_ylabel() == 'sprung_pitch_deg'
    assert repr(run).startswith('<FullVehicleRun 3 axles, 501 steps')


def test_a_nonlinear_full_vehicle_run_counts_each_wheels_lift_offs(truck):
    """A lane change at 5 m/s^2 lifts the tandem's inner wheels (load B) and no front one."""
    settings = ScenarioSettings(scenario='lane_change', duration_s=4.0,
                                lateral_amplitude_m_per_s2=5.0, lateral_frequency_hz=0.25)
    run = panhard_ros.simulate(truck, settings, duration_s=4.0, model='nonlinear')
    assert run.model.nonlinear and run.model.model.n_coordinates == 14
    assert repr(run).startswith('<FullVehicleRun 3 axles, 4001 steps')
    figures = run.figures()
    for wheel in ('rear1_left', 'rear2_left'):
        assert figures[f'tyre_lift_offs_{wheel}'] == run.events[f'lift_offs_{wheel}'] >= 1
        # The model's own contact: off the road, its tyre carries nothing (never pulls).
        off = run[f'{wheel}_in_contact'] == 0.0
        axle, _, side = wheel.rpartition('_')
        assert off.any() and np.all(run[f'{axle}_tyre_{side}'][off] == 0.0)
    assert figures['tyre_lift_offs_front_left'] == 0 and run['tyre_lift_off'].max() == 1.0
    assert min(run[f'{a}_tyre_{s}'].min() for a in ('front', 'rear1', 'rear2')
               for s in ('left', 'right')) >= 0.0
    assert run._title().startswith('nonlinear full vehicle')


def test_a_full_vehicle_refuses_what_it_does_not_have(truck):
    with pytest.raises(ValueError, match='open loop'):
        panhard_ros.simulate(truck, 'lane_change', duration_s=1.0, controller='roll_lqr')
    with pytest.raises(ValueError, match=r'expected \(samples, 14\)'):
        panhard_ros.simulate(truck, np.zeros((10, 5)))
