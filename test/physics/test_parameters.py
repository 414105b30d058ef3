"""Vehicle parameters: defaults, YAML loading and validation."""

import math
from pathlib import Path

from panhard_ros.physics import parameters as P
import pytest
import yaml

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'highway_bus.yaml'


def test_defaults_are_the_thesis_bus():
    p = P.VehicleParameters()
    assert p.sprung_mass_kg == 14111.0
    assert p.spring_rate_n_per_m == 480e3
    assert p.rod_length_m == pytest.approx(0.8)
    assert p.sprung_cg_height_m == pytest.approx(1.22)
    assert p.axle_end_sign == -1.0


def test_every_default_names_its_source_and_unit():
    for row in P.schema(P.VehicleParameters):
        assert row['source'], row['name']
        assert 'description' in row and row['description'], row['name']
        if isinstance(row['default'], float):
            assert row['unit'], row['name']


def test_built_in_config_equals_library_defaults():
    vehicle, options = P.load(CONFIG)
    assert vehicle == P.VehicleParameters()
    assert options == P.ModelOptions()


def test_ros_parameters_file_and_flat_mapping_load_the_same():
    flat = {'vehicle': {'spring_rate_n_per_m': 350e3}, 'model': {'dof': 9}}
    ros = {'sim_node': {'ros__parameters': flat}}
    assert P.from_mapping(flat) == P.from_mapping(ros)
    vehicle, options = P.from_mapping(flat)
    assert vehicle.spring_rate_n_per_m == 350e3 and options.dof == 9


def test_integer_yaml_value_for_a_float_parameter_is_accepted(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text(yaml.safe_dump({'vehicle': {'sprung_mass_kg': 12000}}))
    vehicle, _ = P.load(path)
    assert vehicle.sprung_mass_kg == 12000.0 and isinstance(vehicle.sprung_mass_kg, float)


@pytest.mark.parametrize(
    'name,value,fragment',
    [
        ('sprung_mass_kg', 0.0, 'must be > 0'),
        ('unsprung_roll_inertia_kg_m2', -1.0, 'must be > 0'),
        ('spring_rate_n_per_m', -480e3, 'must be > 0'),
        ('tyre_vertical_stiffness_n_per_m', math.nan, 'must be finite'),
        ('damping_n_s_per_m', math.inf, 'must be finite'),
        ('damping_n_s_per_m', -1.0, 'must be >= 0'),
        ('rod_axle_half_track_m', 0.0, 'must be > 0'),
        ('rod_installation_angle_rad', 1.0, 'must be <='),
        ('rod_axle_end_side', 'middle', 'must be one of'),
        ('sprung_mass_kg', 'heavy', 'expected a number'),
        ('sprung_cg_above_base_m', 0.7, 'spring tops would lie below'),
        ('rod_above_unsprung_cg_m', -0.5, 'below the road'),
        ('sprung_cg_lateral_offset_m', 0.6, 'must be <='),
    ],
)
def test_invalid_values_are_refused_naming_parameter_and_value(name, value, fragment):
    with pytest.raises(P.ParameterError) as err:
        P.VehicleParameters(**{name: value})
    text = str(err.value)
    assert name in text and fragment in text
    if not isinstance(value, str):
        assert repr(value) in text or str(value) in text


def test_spring_of_negative_length_is_refused():
    with pytest.raises(P.ParameterError, match='spring length at rest'):
        P.VehicleParameters(
            rod_above_unsprung_cg_m=-0.3, sprung_cg_above_rod_m=0.3, sprung_cg_above_base_m=0.05
        )


def test_unknown_parameter_in_yaml_is_refused(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text(yaml.safe_dump({'vehicle': {'spring_rate': 1.0}}))
    with pytest.raises(P.ParameterError, match=r'unknown parameter\(s\) spring_rate'):
        P.load(path)


def test_model_options_are_validated():
    with pytest.raises(P.ParameterError, match='dof = 7'):
        P.ModelOptions(dof=7)
    with pytest.raises(P.ParameterError, match='overturning_moment'):
        P.ModelOptions(overturning_moment='yes')


def test_mirrored_vehicle_swaps_rod_side_and_offset():
    p = P.VehicleParameters(sprung_cg_lateral_offset_m=0.01)
    m = p.mirrored()
    assert m.rod_axle_end_side == 'left' and m.sprung_cg_lateral_offset_m == -0.01
    assert m.mirrored() == p


def vehicle_section(path):
    return yaml.safe_load(path.read_text())['/**']['ros__parameters']['vehicle']


# The roll-plane vehicles (the full vehicles' files are test_full_vehicle_parameters's).
CONFIGS = sorted(p for p in CONFIG.parent.glob('*.yaml') if 'axles' not in vehicle_section(p))
BASES = {'highway_bus_offset_payload': 'highway_bus', 'heavy_truck_offset_payload': 'heavy_truck'}


@pytest.mark.parametrize('path', CONFIGS, ids=lambda p: p.stem)
def test_every_config_sets_every_vehicle_value_with_its_source(path):
    """No value falls back to the bus defaults unseen, and each one says where it comes from."""
    assert set(vehicle_section(path)) == {row['name'] for row in P.schema(P.VehicleParameters)}
    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        key = line.strip().split(':')[0]
        if line.startswith('      ') and key in vehicle_section(path):
            comment = lines[i - 1].strip()
            assert comment.startswith('#') and ';' in comment, f'{path.name}: {key} has no source'
            if 'assumed' in comment:
                assert len(comment.split('assumed', 1)[1]) > 5, f'{key}: assumed, but why?'
    P.load(path)   # and it validates


@pytest.mark.parametrize('variant, base', BASES.items())
def test_offset_payload_variants_differ_only_in_the_cg_offset(variant, base):
    folder = CONFIG.parent
    a, _ = P.load(folder / f'{variant}.yaml')
    b, _ = P.load(folder / f'{base}.yaml')
    assert a.sprung_cg_lateral_offset_m > 0.0 == b.sprung_cg_lateral_offset_m
    assert a == b.with_values(sprung_cg_lateral_offset_m=a.sprung_cg_lateral_offset_m)


def test_truck_values_are_the_seeds_table_1_summed_per_side():
    truck, _ = P.load(CONFIG.parent / 'heavy_truck.yaml')
    assert truck.sprung_mass_kg == 7200.0
    assert truck.unsprung_mass_kg == 353.0 + 2 * 653.0
    assert truck.spring_rate_n_per_m == pytest.approx(295.3e3 + 2 * 797.3e3)
    assert truck.damping_n_s_per_m == pytest.approx(2.9e3 + 2 * 5.9e3)
    assert truck.tyre_vertical_stiffness_n_per_m == pytest.approx(1100e3 + 2 * 2200e3)
    assert truck.tyre_vertical_damping_n_s_per_m == pytest.approx(0.4e3 + 2 * 0.8e3)
