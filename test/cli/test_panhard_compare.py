"""panhard-compare: the linear and the nonlinear vehicle on seed 002's pothole, offline."""

from panhard_ros.cli import compare


def test_the_default_is_seed_002s_pothole_and_the_two_part(tmp_path, capsys):
    plot = tmp_path / 'compare.png'
    assert compare.main(['--duration', '2.5', '--plot', str(plot)]) == 0
    out = capsys.readouterr().out
    assert 'heavy_truck_offset_payload, pothole (pothole.depth_m:=0.05' in out
    rows = {line.split('|')[1].strip(): [c.strip() for c in line.split('|')[2:4]]
            for line in out.splitlines() if line.startswith('| ') and 'figure' not in line}
    linear, nonlinear = zip(*[map(float, rows[k]) for k in (
        'smallest tyre force (kN)', 'lift-offs')])
    assert linear[0] < -50.0 and nonlinear[0] == 0.0
    assert linear[1] > nonlinear[1] >= 1
    assert plot.is_file() and plot.stat().st_size > 10_000


def test_a_bad_setting_is_refused_naming_it(capsys):
    assert compare.main(['-p', 'pothole.depth:=0.05']) == 2
    assert 'pothole.depth' in capsys.readouterr().err
    assert compare.main(['-p', 'pothole.depth_m']) == 2
    assert 'NAME:=VALUE' in capsys.readouterr().err
