"""
Start sim_node and excitation_node: a vehicle configuration, a scenario and, optionally, recording.

    ros2 launch panhard_ros demo.launch.py
    ros2 launch panhard_ros demo.launch.py config:=heavy_truck.yaml scenario:=pothole \
        duration_s:=10.0 recording_path:=/tmp/panhard
    ros2 launch panhard_ros demo.launch.py --show-args

`config` is a file name in share/panhard_ros/config (.yaml optional) or a path; one that does not
exist stops the launch, naming it and listing the shipped configs. With duration_s > 0 the launch
shuts down when the scenario ends (excitation_node exits), which also closes the recording.
Floating-point arguments need a decimal point (30.0), as rclpy does not take an integer for a
float parameter.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction
from launch.actions import RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from panhard_ros.resources import launch_vehicle_config, SCENARIO_LAUNCH_ARGUMENTS


def nodes(context):
    """Resolve the config file (or stop the launch naming it), then the two nodes."""
    name = LaunchConfiguration('config').perform(context)
    config = launch_vehicle_config(name, 'demo.launch.py')
    use_sim_time = LaunchConfiguration('use_sim_time')
    sim = Node(
        package='panhard_ros', executable='sim_node', name='sim_node', output='screen',
        parameters=[config, {'recording.path': LaunchConfiguration('recording_path'),
                             'use_sim_time': use_sim_time}])
    excitation = Node(
        package='panhard_ros', executable='excitation_node', name='excitation_node',
        output='screen',
        parameters=[{'scenario': LaunchConfiguration('scenario'),
                     'duration_s': LaunchConfiguration('duration_s'),
                     'seed': LaunchConfiguration('seed'),
                     'use_sim_time': use_sim_time}])
    stop_with_the_scenario = RegisterEventHandler(OnProcessExit(
        target_action=excitation,
        on_exit=[EmitEvent(event=Shutdown(reason='the scenario has ended'))]))
    return [sim, excitation, stop_with_the_scenario]


def generate_launch_description():
    """Declare the arguments; the nodes follow once `config` is resolved."""
    arguments = [
        DeclareLaunchArgument(name, default_value=default,
                              description=description + (' (0.0: until stopped)'
                                                         if name == 'duration_s' else ''))
        for name, default, description in SCENARIO_LAUNCH_ARGUMENTS]
    arguments.append(DeclareLaunchArgument('use_sim_time', default_value='false',
                                           description='run both nodes on /clock'))
    return LaunchDescription([*arguments, OpaqueFunction(function=nodes)])
