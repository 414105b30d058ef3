"""
A deterministic closed loop: excitation_node, sim_node in lockstep and the example controller.

    ros2 launch panhard_ros closed_loop.launch.py
    ros2 launch panhard_ros closed_loop.launch.py scenario:=random_road duration_s:=20.0 \
        recording_path:=/tmp/closed_loop

sim_node drives /clock (lockstep.enabled) a control period at a time, each once the
controller's anti-roll command for it and the excitation's samples are in; excitation_node and
controller_node run on that clock. The vehicle file (`config`) goes to sim_node and the
controller alike (its parameters are under /**), as do the actuator settings. The launch ends
when sim_node reaches the scenario's end (lockstep.end_time_s). A bad argument starts nothing; a
node that exits with a non-zero code stops the launch, which then exits non-zero naming it.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction
from launch.actions import RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from panhard_ros.resources import launch_vehicle_config, SCENARIO_LAUNCH_ARGUMENTS
from panhard_ros.ros.launching import SCENARIO_ARGUMENTS, scenario_parameters, stop_on_failure

LAUNCH_FILE = 'closed_loop.launch.py'
START_S = 1.0            # lockstep.start_time_s: the first state
EXCITATION_START_S = 1.5  # the excitation's first sample, and lockstep.inputs_start_s


def nodes(context):
    """Resolve and check the arguments (or stop the launch naming them), then the three nodes."""
    config = launch_vehicle_config(LaunchConfiguration('config').perform(context), LAUNCH_FILE)
    scenario = scenario_parameters(LAUNCH_FILE, {
        name: LaunchConfiguration(name).perform(context) for name in SCENARIO_ARGUMENTS})
    duration_s = scenario['duration_s']
    actuator = {'actuator.anti_roll_enabled': True}
    sim = Node(
        package='panhard_ros', executable='sim_node', name='sim_node', output='screen',
        parameters=[config, actuator, {
            'lockstep.enabled': True, 'lockstep.start_time_s': START_S,
            'lockstep.inputs_start_s': EXCITATION_START_S,
            'lockstep.end_time_s': EXCITATION_START_S + duration_s,
            'recording.path': LaunchConfiguration('recording_path')}])
    excitation = Node(
        package='panhard_ros', executable='excitation_node', name='excitation_node',
        output='screen',
        parameters=[{**scenario, 'start_time_s': EXCITATION_START_S, 'use_sim_time': True}])
    controller = Node(package='panhard_ros', executable='controller_node',
                      name='controller_node', output='screen',
                      parameters=[config, actuator, {'use_sim_time': True}])
    stop_with_the_run = RegisterEventHandler(OnProcessExit(
        target_action=sim, on_exit=[EmitEvent(event=Shutdown(reason='the run has ended'))]))
    return [sim, excitation, controller, stop_with_the_run, *stop_on_failure(LAUNCH_FILE, {
        'sim_node': sim, 'excitation_node': excitation, 'controller_node': controller})]


def generate_launch_description():
    """Declare the arguments; the nodes follow once `config` is resolved."""
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=description)
          for name, default, description in SCENARIO_LAUNCH_ARGUMENTS),
        OpaqueFunction(function=nodes),
    ])
