"""Full-vehicle files: what they hold, and each bad value named with its section."""

from dataclasses import fields, replace
from pathlib import Path

import numpy as np
from panhard_ros.physics.full_vehicle_parameters import (
    AxleParameters, BodyParameters, BogieParameters, flat_parameters, flat_specs,
    full_vehicle_from_mapping, is_full_vehicle, load_full_vehicle, LOCATION_FIELDS,
    PayloadParameters, ros_parameters, vehicle_from_flat,
)
from panhard_ros.physics.kinetostatics import KinetostaticModel, RollCentreTable
from panhard_ros.physics.parameters import load, ParameterError, VehicleParameters
from panhard_ros.resources import config_path
import pytest
import yaml

LOADS = ('a', 'b', 'e')


def truck_parameters():
    return ros_parameters(yaml.safe_load(config_path('three_axle_truck.yaml').read_text()))


def test_the_truck_file_is_a_full_vehicle_of_three_axles_and_a_tandem():
    body = truck_parameters()
    assert is_full_vehicle(body)
    vehicle, options = full_vehicle_from_mapping(body)
    assert vehicle.axle_names == ('front', 'rear1', 'rear2')
    assert vehicle.wheel_names[:2] == ('front_left', 'front_right')
    assert vehicle.bogie_of('rear2')[0] == 'tandem'
    assert vehicle.bogie_of('front') is None
    # Seeds 001/002, Table 1.
    assert vehicle.body.sprung_mass_kg == 7200.0
    assert vehicle.body.sprung_pitch_inertia_kg_m2 == 100000.0
    assert vehicle.axles[0].x_m == 3.757
    assert vehicle.bogies[0].pivot_x_m == -2.441
    assert options.kind == 'linear'


@pytest.mark.parametrize('load', LOADS)
def test_the_load_files_are_the_truck_with_its_payloads(load):
    """Each load's file is the truck's, value for value, with two payloads: one truck, once."""
    base = truck_parameters()
    loaded = ros_parameters(yaml.safe_load(
        config_path(f'three_axle_truck_load_{load}.yaml').read_text()))
    assert loaded['vehicle'].pop('payloads') == ['ma', 'mb']
    payloads = loaded.pop('payload')
    assert base['vehicle'].pop('payloads') == []
    assert loaded == base
    assert set(payloads) == {'ma', 'mb'}


def test_the_roll_plane_files_are_not_full_vehicles():
    values = ros_parameters(yaml.safe_load(config_path('heavy_truck.yaml').read_text()))
    assert not is_full_vehicle(values)


def changed(edit):
    body = truck_parameters()
    edit(body)
    return body


@pytest.mark.parametrize('edit, message', [
    (lambda b: b['axle']['rear1'].update(x_m=4.0),
     r'axle.rear1.x_m = 4.0 m: the axles are listed front to back'),
    (lambda b: b['axle']['front'].update(spring_rate_n_per_m=-1.0),
     r'axle.front.spring_rate_n_per_m = -1.0 N/m: must be > 0'),
    (lambda b: b['axle']['front'].update(stiffness=1.0),
     r'axle.front: unknown parameter\(s\) stiffness'),
    (lambda b: b['vehicle'].update(axles=['front', 'front']), r'vehicle.axles .* repeated'),
    (lambda b: b['vehicle'].update(axles=['front', 'Rear']), r"'Rear' is not a name"),
    (lambda b: b['bogie']['tandem'].update(axles=['rear1', 'rear3']),
     r"bogie.tandem.axles: 'rear3' is not one of vehicle.axles"),
    (lambda b: b['bogie']['tandem'].update(pivot_x_m=0.0),
     r'bogie.tandem.pivot_x_m = 0.0 m: the pivot must lie between its axles'),
    (lambda b: b['axle']['front'].update(lateral_location='leaf'),
     r"axle.front.lateral_location = 'leaf': must be one of"),
    (lambda b: b['axle']['front'].update(lateral_stiffness_n_per_m=0.0),
     r'axle.front.lateral_stiffness_n_per_m = 0.0: an axle located by a lateral spring'),
    (lambda b: b['vehicle'].update(payloads=['ma']),
     r'payload.ma: listed in vehicle.payloads but has no section'),
    (lambda b: b.update(payload={'mb': {'mass_kg': 10.0}}),
     r'payload: mb not listed in vehicle.payloads'),
    (lambda b: b['model'].update(kind='quadratic'), r"model.kind = 'quadratic'"),
    (lambda b: b['axle']['front'].update(spring_top_height_m=0.4),
     r'axle.front.spring_top_height_m = 0.4 m: the spring tops must lie above the axle cg'),
    (lambda b: b['vehicle'].update(axles='front'), r"vehicle.axles = 'front': expected a list"),
    (lambda b: b['axle']['rear1'].update(rod_axle_end_side='left'),
     r'axle.rear1.rod_axle_end_side: only an axle with lateral_location panhard_rod has it'),
])
def test_a_bad_value_is_named(edit, message):
    with pytest.raises(ParameterError, match=message):
        full_vehicle_from_mapping(changed(edit))


def test_a_full_vehicle_file_may_choose_the_nonlinear_model():
    vehicle, options = full_vehicle_from_mapping(changed(
        lambda b: b['model'].update(kind='nonlinear')))
    assert options.kind == 'nonlinear' and vehicle.axle_names == ('front', 'rear1', 'rear2')


def test_a_file_error_names_the_file(tmp_path):
    path = tmp_path / 'truck.yaml'
    body = changed(lambda b: b['axle']['rear2'].update(unsprung_mass_kg=0.0))
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': body}}))
    with pytest.raises(ParameterError, match=rf'{path}: axle.rear2.unsprung_mass_kg = 0.0'):
        load_full_vehicle(path)


@pytest.mark.parametrize('name', ['three_axle_truck'] + [f'three_axle_truck_load_{k}'
                                                         for k in LOADS])
def test_every_value_is_set_with_its_source(name):
    """No value falls back to a default unseen; each says where it comes from, or why assumed."""
    path = config_path(f'{name}.yaml')
    body = ros_parameters(yaml.safe_load(path.read_text()))
    sections = [(BodyParameters, body['vehicle'], ('axles', 'bogies', 'payloads'))]
    sections += [(AxleParameters, values, ()) for values in body['axle'].values()]
    other = {'panhard_rod': 'lateral_spring', 'lateral_spring': 'panhard_rod'}
    sections += [(BogieParameters, values, ()) for values in body['bogie'].values()]
    sections += [(PayloadParameters, values, ()) for values in body.get('payload', {}).values()]
    for cls, values, lists in sections:
        expected = {f.name for f in fields(cls)} | set(lists)
        if cls is AxleParameters:   # what the other lateral location has is not set
            expected -= set(LOCATION_FIELDS[other[values['lateral_location']]])
        assert set(values) == expected, cls.__name__
    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        if line.strip().startswith('#') or ':' not in line or line.strip().endswith(':'):
            continue
        comment = lines[i - 1].strip()
        assert comment.startswith('#') and ';' in comment, f'{name}: {line.strip()}'
        if 'assumed' in comment:
            assert len(comment.split('assumed', 1)[1]) > 5, f'{line.strip()}: assumed, but why?'
    load_full_vehicle(path)


def test_a_roll_plane_loader_refuses_a_full_vehicle():
    with pytest.raises(ParameterError, match=r"vehicle.axles = \['front', 'rear1', 'rear2'\]: "
                                             'these are the parameters of a full vehicle'):
        load(config_path('three_axle_truck.yaml'))


def flat(path):
    """Return a params file's values as flat node parameters (name -> value)."""
    return flat_parameters(ros_parameters(yaml.safe_load(Path(path).read_text())))


def test_the_flat_specs_are_the_files_parameters_and_build_its_vehicle():
    values = flat(config_path('three_axle_truck_load_b.yaml'))
    specs = {spec.name: spec for spec in flat_specs(values)}
    assert set(values) <= set(specs)
    # A lateral-spring axle has no rod fields; what shapes the model is read-only.
    assert 'axle.front.rod_axle_half_track_m' not in specs
    assert 'axle.front.lateral_stiffness_n_per_m' in specs
    for name in ('vehicle.axles', 'vehicle.bogies', 'vehicle.payloads',
                 'axle.front.lateral_location', 'bogie.tandem.axles', 'model.kind'):
        assert specs[name].read_only, name
    assert specs['vehicle.axles'].names and specs['vehicle.axles'].allowed() == 'list of names'
    for name, value in values.items():
        specs[name].check(value)
    vehicle, options = vehicle_from_flat(values)
    assert (vehicle, options) == load_full_vehicle(config_path('three_axle_truck_load_b.yaml'))
    # A rod-located axle has the rod's fields instead.
    rod = flat_specs({'vehicle.axles': ['solo'], 'axle.solo.lateral_location': 'panhard_rod'})
    names = {spec.name for spec in rod}
    assert 'axle.solo.rod_axle_half_track_m' in names
    assert 'axle.solo.lateral_stiffness_n_per_m' not in names


def test_a_list_of_names_is_checked_as_one():
    spec = next(s for s in flat_specs({'vehicle.axles': ['a']}) if s.name == 'vehicle.axles')
    spec.check(['front', 'rear'])
    spec.check(None)   # a params file's [] (rcl: no value)
    for bad in ('front', ['front', 2], 3.0):
        with pytest.raises(ParameterError, match='vehicle.axles'):
            spec.check(bad)
    with pytest.raises(ParameterError, match="'Front' is not a name"):
        flat_specs({'vehicle.axles': ['Front']})
    with pytest.raises(ParameterError, match=r"vehicle.axles = \['a', 'a'\]: a name is repeated"):
        flat_specs({'vehicle.axles': ['a', 'a']})


def test_vehicle_from_flat_builds_either_kind():
    assert vehicle_from_flat({'vehicle.sprung_mass_kg': 9000.0})[0] == replace(
        VehicleParameters(), sprung_mass_kg=9000.0)
    vehicle, _ = vehicle_from_flat(flat(config_path('three_axle_truck.yaml')))
    assert vehicle.axle_names == ('front', 'rear1', 'rear2')


@pytest.mark.parametrize('angle_rad', [0.0, 0.1, -0.2])
@pytest.mark.parametrize('side', ['right', 'left'])
def test_the_geometric_roll_centre_is_on_the_rods_line_at_the_centre_plane(angle_rad, side):
    """On the rod's line through E and S, at the body's centre plane; level: E's height."""
    p = replace(VehicleParameters(), rod_installation_angle_rad=angle_rad,
                rod_axle_end_side=side)
    axle = AxleParameters.from_roll_plane(p)
    dy, dz = axle.roll_centre_offset_m
    assert axle.centre_y_m + dy == pytest.approx(0.0, abs=1e-15)   # the centre plane
    s = axle.axle_end_sign
    e = np.array([s * axle.rod_axle_half_track_m, axle.rod_above_unsprung_cg_m])
    direction = np.array([-s * np.cos(angle_rad), np.sin(angle_rad)])
    along = np.array([dy, dz]) - e
    assert direction[0] * along[1] - direction[1] * along[0] == pytest.approx(0.0, abs=1e-15)
    if angle_rad == 0.0:
        # The roll plane's kinetostatic roll centre at rest, for a level rod: the same point.
        table = RollCentreTable(KinetostaticModel(p), 1e4, nodes_per_side=4)
        assert table(0.0)[:2] == pytest.approx((dy, dz), abs=1e-12)
    spring = replace(axle, lateral_location='lateral_spring')
    assert spring.roll_centre_offset_m == (0.0, axle.rod_above_unsprung_cg_m)
