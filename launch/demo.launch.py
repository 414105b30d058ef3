"""
Start sim_node and excitation_node: a vehicle configuration, a scenario and, optionally, recording.

    ros2 launch panhard_ros demo.launch.py
    ros2 launch panhard_ros demo.launch.py config:=heavy_truck.yaml scenario:=pothole \
        duration_s:=10 recording_path:=/tmp/panhard
    ros2 launch panhard_ros demo.launch.py --show-args

`config` is a file name in share/panhard_ros/config (.yaml optional) or a path; one that does not
exist, or a scenario argument excitation_node would refuse, stops the launch before anything
starts, naming it. With duration_s > 0 the launch shuts down when the scenario ends
(excitation_node exits 0), which also closes the recording. A node that exits with another code
stops the launch, which then exits non-zero naming it.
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

LAUNCH_FILE = 'demo.launch.py'


def nodes(context):
    """Resolve and check the arguments (or stop the launch naming them), then the two nodes."""
    config = launch_vehicle_config(LaunchConfiguration('config').perform(context), LAUNCH_FILE)
    scenario = scenario_parameters(LAUNCH_FILE, {
        name: LaunchConfiguration(name).perform(context) for name in SCENARIO_ARGUMENTS})
    use_sim_time = LaunchConfiguration('use_sim_time')
    sim = Node(
        package='panhard_ros', executable='sim_node', name='sim_node', output='screen',
        parameters=[config, {'recording.path': LaunchConfiguration('recording_path'),
                             'use_sim_time': use_sim_time}])
    excitation = Node(
        package='panhard_ros', executable='excitation_node', name='excitation_node',
        output='screen', parameters=[{**scenario, 'use_sim_time': use_sim_time}])

    def scenario_ended(event, _):
        if event.returncode == 0:
            return [EmitEvent(event=Shutdown(reason='the scenario has ended'))]
        return None

    return [sim, excitation,
            *stop_on_failure(LAUNCH_FILE, {'sim_node': sim, 'excitation_node': excitation}),
            RegisterEventHandler(OnProcessExit(target_action=excitation,
                                               on_exit=scenario_ended))]


def generate_launch_description():
    """Declare the arguments; the nodes follow once they are resolved."""
    arguments = [
        DeclareLaunchArgument(name, default_value=default,
                              description=description + (' (0: until stopped)'
                                                         if name == 'duration_s' else ''))
        for name, default, description in SCENARIO_LAUNCH_ARGUMENTS]
    arguments.append(DeclareLaunchArgument('use_sim_time', default_value='false',
                                           description='run both nodes on /clock'))
    return LaunchDescription([*arguments, OpaqueFunction(function=nodes)])
