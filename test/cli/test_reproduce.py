"""panhard-reproduce: the fixed-form CSV files, the plots and the printed comparison."""

import csv

import numpy as np
from panhard_ros.cli import reproduce
import pytest
import yaml


@pytest.fixture(scope='module')
def bus_run(tmp_path_factory):
    out = tmp_path_factory.mktemp('reproduce')
    assert reproduce.main(['--out', str(out)]) == 0
    return out


def read(path):
    with open(path, newline='') as f:
        return list(csv.DictReader(f))


def test_table_4_1_csv_has_its_fixed_form(bus_run):
    rows = read(bus_run / 'table_4_1.csv')
    assert list(rows[0]) == ['model', 'mode', 'frequency_hz', 'damping_ratio']
    for model, count in (('5dof', 5), ('9dof', 9)):
        freqs = [float(r['frequency_hz']) for r in rows if r['model'] == model]
        assert len(freqs) == count and freqs == sorted(freqs)
    first = [r['mode'] for r in rows if r['model'] == '5dof']
    assert first == ['sprung_roll', 'sprung_bounce', 'sprung_lateral', 'unsprung_vertical',
                     'unsprung_roll']


def test_kinetostatics_csv_has_its_fixed_form(bus_run):
    rows = read(bus_run / 'kinetostatics.csv')
    assert tuple(rows[0]) == reproduce.KINETOSTATIC_COLUMNS
    forces = np.array([float(r['lateral_force_n']) for r in rows])
    np.testing.assert_allclose(forces, np.arange(-44.5e3, 44.6e3, 1e3))
    first = {k: float(v) for k, v in rows[0].items()}
    # F_y = -44.5 kN (toward E on the right): positive roll, cg moves right, z up from axle cg.
    assert np.degrees(first['sprung_roll_rad']) == pytest.approx(3.893, rel=0.02)
    assert first['cg_y_m'] < 0 and first['cg_z_m'] == pytest.approx(0.72, abs=2e-3)


def test_plots_are_png_files(bus_run):
    pngs = sorted(bus_run.glob('fig_*.png'))
    assert len(pngs) == 8
    for png in pngs:
        assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' and png.stat().st_size > 10_000


def test_printed_comparison(bus_run, capsys, tmp_path):
    assert reproduce.main(['--out', str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert 'Table 4.1 5dof sprung_roll' in printed and '2.4 F toward_E: roll stiffness' in printed


def test_other_vehicle_and_bad_parameters(tmp_path, capsys):
    good = tmp_path / 'soft.yaml'
    good.write_text(yaml.safe_dump({'vehicle': {'spring_rate_n_per_m': 350e3}}))
    assert reproduce.main(['--out', str(tmp_path / 'soft'), '--params', str(good)]) == 0
    assert 'this vehicle differs' in capsys.readouterr().out
    rows = read(tmp_path / 'soft' / 'table_4_1.csv')
    assert float(rows[0]['frequency_hz']) == pytest.approx(0.56, rel=0.03)
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump({'vehicle': {'sprung_mass_kg': -1.0}}))
    assert reproduce.main(['--out', str(tmp_path / 'bad'), '--params', str(bad)]) == 2
    assert 'sprung_mass_kg = -1.0' in capsys.readouterr().err
