"""The package as a ROS user gets it: colcon build, the install tree ros2 run needs, a run."""

import ast
import os
from pathlib import Path
import py_compile
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ElementTree

from nav_msgs.msg import Odometry
from panhard_ros.excitation.scenarios import SCENARIOS
from panhard_ros.resources import SCENARIO_LAUNCH_ARGUMENTS
from panhard_ros.ros import controller_node, excitation_node, sim_node
from panhard_ros.ros.launching import SCENARIO_ARGUMENTS
import pytest
import rclpy

ROOT = Path(__file__).resolve().parents[1]
EXECUTABLES = ('sim_node', 'excitation_node', 'controller_node', 'reproduce', 'replay', 'study',
               'panhard-demo', 'panhard-closed-loop', 'prepare')
# What a user's shell has: no checkout on the path, numba's cache where it goes by default.
USER_ENV = {k: v for k, v in os.environ.items() if k not in ('PYTHONPATH', 'NUMBA_CACHE_DIR')}


def colcon():
    found = shutil.which('colcon', path=str(Path(sys.executable).parent))
    return found or shutil.which('colcon')


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    ws = tmp_path_factory.mktemp('ws')
    result = subprocess.run(
        [colcon(), 'build', '--base-paths', str(ROOT), '--build-base', str(ws / 'build'),
         '--install-base', str(ws / 'install')],
        cwd=ws, capture_output=True, text=True, timeout=600, env=USER_ENV)
    assert result.returncode == 0, result.stdout + result.stderr
    return ws / 'install'


@pytest.mark.colcon
def test_install_tree_is_what_ros2_run_needs(install):
    prefix = install / 'panhard_ros'
    assert (prefix / 'share/ament_index/resource_index/packages/panhard_ros').is_file()
    assert (prefix / 'share/panhard_ros/package.xml').is_file()
    configs = sorted((prefix / 'share/panhard_ros/config').glob('*.yaml'))
    assert [c.name for c in configs] == sorted(p.name for p in (ROOT / 'config').glob('*.yaml'))
    assert (prefix / 'share/panhard_ros/studies/thesis_4_5.yaml').is_file()
    for exe in EXECUTABLES:
        path = prefix / 'lib/panhard_ros' / exe
        assert path.is_file() and os.access(path, os.X_OK), exe
    assert (install / 'setup.bash').is_file()


def first_odometry(context, proc, topic, deadline):
    """Return the first Odometry on `topic` before the monotonic `deadline`, or fail."""
    node = rclpy.create_node('probe', context=context)
    got = []
    node.create_subscription(Odometry, topic, got.append, 10)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        while not got and time.monotonic() < deadline and proc.poll() is None:
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.shutdown()
        node.destroy_node()
    assert got, proc.stderr.read() if proc.poll() is not None else f'no message on {topic}'
    return got[0]


@pytest.mark.colcon
def test_installed_sim_node_runs_publishes_and_exits_cleanly_on_sigint(install, ros_context):
    # What `ros2 run panhard_ros sim_node` does: source the install, find <prefix>/lib/<pkg>/<exe>.
    script = (
        f'source {install}/setup.bash && '
        'prefix=$(echo "$AMENT_PREFIX_PATH" | tr ":" "\\n" | while read p; do '
        '[ -x "$p/lib/panhard_ros/sim_node" ] && echo "$p" && break; done) && '
        'exec "$prefix/lib/panhard_ros/sim_node" --ros-args --params-file '
        '"$prefix/share/panhard_ros/config/highway_bus.yaml" -r __ns:=/colcon_test'
    )
    proc = subprocess.Popen(['bash', '-c', script], env=USER_ENV, cwd='/', stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        first = first_odometry(ros_context, proc, '/colcon_test/sprung/odometry', time.monotonic()
                               + 30.0)
        assert first.header.frame_id == 'road' and first.child_frame_id == 'sprung_mass'
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=2)
        assert time.monotonic() - sent < 2.0
        assert proc.returncode == 0, err
    finally:
        if proc.poll() is None:
            proc.kill()


@pytest.mark.colcon
def test_the_build_compiles_the_kernels_into_the_install(install):
    """The build runs `prepare`: numba's cache of both kernels beside the installed sources."""
    lib = install / 'panhard_ros/lib'
    physics = next(lib.glob('python3*/site-packages/panhard_ros/physics'))
    cached = {path.name.split('.')[0] for path in (physics / '__pycache__').glob('*.nbi')}
    assert {'nonlinear_kernel', 'full_vehicle_kernel'} <= cached, cached
    log = (install.parent / 'log/latest_build/panhard_ros/stdout.log').read_text()
    assert "the nonlinear full vehicle's kernel: compiled in" in log, log[-2000:]


@pytest.mark.colcon
def test_the_first_ros2_run_of_the_nonlinear_truck_loads_its_kernel_and_publishes(
        install, ros_context):
    """
    A fresh install's first start of the nonlinear full vehicle: its kernel is ready, not compiled.

    (How soon it publishes is a benchmark's: 1.5 s, doc/performance.md; the wait here only bounds
    a hang, well above the 35 s a compile would take.)
    """
    script = (f'source {install}/setup.bash && exec {install}/panhard_ros/lib/panhard_ros/'
              f'sim_node --ros-args --params-file {install}/panhard_ros/share/panhard_ros/'
              'config/three_axle_truck_load_b.yaml -p model.kind:=nonlinear -r __ns:=/first_run')
    started = time.monotonic()
    proc = subprocess.Popen(['bash', '-c', script], env=USER_ENV, cwd='/',
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first_odometry(ros_context, proc, '/first_run/sprung/odometry', started + 120.0)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=10)
        assert proc.returncode == 0, err
        assert 'compiling' not in err, err
    finally:
        if proc.poll() is None:
            proc.kill()


def run_installed(install, exe, *args, timeout=120):
    """Run lib/panhard_ros/<exe> from the sourced install, without this checkout on the path."""
    script = f'source {install}/setup.bash && exec {install}/panhard_ros/lib/panhard_ros/{exe} '
    script += ' '.join(str(a) for a in args)
    return subprocess.run(['bash', '-c', script], env=USER_ENV, cwd='/', capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.colcon
def test_installed_reproduce_runs(install, tmp_path):
    result = run_installed(install, 'reproduce', '--out', tmp_path)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / 'table_4_1.csv').is_file() and (tmp_path / 'kinetostatics.csv').is_file()


def launch_calls(path):
    """List (function name, call node) for every call in a launch file."""
    calls = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call):
            name = getattr(node.func, 'id', getattr(node.func, 'attr', ''))
            calls.append((name, node))
    return calls


def literal(node):
    try:
        return ast.literal_eval(node)
    except ValueError:
        return None


@pytest.mark.colcon
def test_launch_file_is_installed_and_names_what_the_install_has(install, tmp_path):
    """launch_ros is not on PyPI: compile the file and check every name it uses."""
    prefix = install / 'panhard_ros'
    launch = prefix / 'share/panhard_ros/launch/demo.launch.py'
    assert launch.is_file()
    py_compile.compile(str(launch), cfile=str(tmp_path / 'demo.pyc'), doraise=True)
    calls = launch_calls(launch)
    nodes = [kw for name, call in calls if name == 'Node'
             for kw in [{k.arg: k.value for k in call.keywords}]]
    assert {literal(n['executable']) for n in nodes} == {'sim_node', 'excitation_node'}
    declared = {
        'sim_node': {spec.name for spec in sim_node.PARAMETERS} | {'use_sim_time'},
        'excitation_node': {spec.name for spec in excitation_node.PARAMETERS} | {'use_sim_time'},
    }
    for n in nodes:
        exe = literal(n['executable'])
        assert literal(n['package']) == 'panhard_ros'
        assert os.access(prefix / 'lib/panhard_ros' / exe, os.X_OK), exe
        for item in n['parameters'].elts:
            if isinstance(item, ast.Dict):
                # (None: the checked scenario arguments, splatted: SCENARIO_ARGUMENTS)
                keys = {literal(k) for k in item.keys if k is not None}
                assert keys <= declared[exe], keys - declared[exe]
    assert set(SCENARIO_ARGUMENTS) <= declared['excitation_node']
    # The arguments it shares with closed_loop.launch.py (panhard_ros.resources), and its own.
    assert 'SCENARIO_LAUNCH_ARGUMENTS' in {getattr(n, 'id', '') for n in ast.walk(
        ast.parse(launch.read_text()))}
    own = {literal(call.args[0]) for name, call in calls
           if name == 'DeclareLaunchArgument' and call.args}
    assert 'use_sim_time' in own
    arguments = {name: default for name, default, _ in SCENARIO_LAUNCH_ARGUMENTS}
    assert (prefix / 'share/panhard_ros/config' / arguments['config']).is_file()
    assert arguments['scenario'] in SCENARIOS
    float(arguments['duration_s'])
    # The arguments are typed and checked before a node starts; a failing node stops it.
    called = {name for name, _ in calls}
    assert {'scenario_parameters', 'stop_on_failure', 'launch_vehicle_config'} <= called


@pytest.mark.colcon
def test_the_closed_loop_launch_is_installed_and_names_what_the_nodes_declare(install, tmp_path):
    """closed_loop.launch.py: sim_node in lockstep, excitation_node and controller_node."""
    prefix = install / 'panhard_ros'
    launch = prefix / 'share/panhard_ros/launch/closed_loop.launch.py'
    py_compile.compile(str(launch), cfile=str(tmp_path / 'closed_loop.pyc'), doraise=True)
    declared = {
        'sim_node': {spec.name for spec in sim_node.PARAMETERS},
        'excitation_node': {spec.name for spec in excitation_node.PARAMETERS},
        'controller_node': {spec.name for spec in controller_node.PARAMETERS},
    }
    nodes = [kw for name, call in launch_calls(launch) if name == 'Node'
             for kw in [{k.arg: k.value for k in call.keywords}]]
    assert {literal(n['executable']) for n in nodes} == set(declared)
    for n in nodes:
        exe = literal(n['executable'])
        assert os.access(prefix / 'lib/panhard_ros' / exe, os.X_OK), exe
        for item in n['parameters'].elts:
            if isinstance(item, ast.Dict):
                keys = {literal(k) for k in item.keys if k is not None} - {'use_sim_time'}
                assert keys <= declared[exe], keys - declared[exe]
    assert "'lockstep.enabled': True" in launch.read_text()
    called = {name for name, _ in launch_calls(launch)}
    assert {'scenario_parameters', 'stop_on_failure', 'launch_vehicle_config'} <= called


@pytest.mark.colcon
def test_installed_excitation_node_lists_its_scenarios(install):
    result = run_installed(install, 'excitation_node', '--help', timeout=60)
    assert result.returncode == 0, result.stderr
    assert all(name in result.stdout for name in SCENARIOS)


@pytest.mark.colcon
def test_the_views_and_view_launch_are_installed(install, tmp_path):
    """RViz, Foxglove and PlotJuggler views in share/; view.launch.py names what they need."""
    prefix = install / 'panhard_ros'
    views = prefix / 'share/panhard_ros/views'
    for name in ('panhard_ros.rviz', 'panhard_ros.foxglove.json', 'panhard_ros.plotjuggler.xml'):
        assert (views / name).is_file(), name
    launch = prefix / 'share/panhard_ros/launch/view.launch.py'
    py_compile.compile(str(launch), cfile=str(tmp_path / 'view.pyc'), doraise=True)
    calls = launch_calls(launch)
    nodes = [{k.arg: literal(k.value) for k in call.keywords} for name, call in calls
             if name == 'Node']
    assert {(n['package'], n['executable']) for n in nodes} == {
        ('panhard_ros', 'sim_node'), ('robot_state_publisher', 'robot_state_publisher'),
        ('rviz2', 'rviz2')}
    assert "'views', 'panhard_ros.rviz'" in launch.read_text()
    called = {name for name, _ in calls}
    assert {'launch_vehicle_config', 'urdf', 'require_packages', 'stop_on_failure'} <= called


def test_package_xml_declares_what_the_launch_files_start_and_import():
    root = Path(__file__).resolve().parents[1]
    depends = {e.text for e in ElementTree.parse(root / 'package.xml').getroot()
               if e.tag == 'exec_depend'}
    assert {'launch', 'launch_ros', 'ament_index_python', 'robot_state_publisher',
            'rviz2'} <= depends
