"""
Start sim_node with robot_state_publisher and RViz on the shipped view (a ROS installation).

    ros2 launch panhard_ros view.launch.py
    ros2 launch panhard_ros view.launch.py config:=heavy_truck.yaml rviz:=false

robot_state_publisher takes the URDF as its `robot_description` parameter, made here from the
same vehicle file sim_node loads (`panhard_ros.ros.robot_model.urdf`), and turns sim_node's
`joint_states` into TF. sim_node also publishes the URDF on `robot_description` (transient
local), and again after a run-time rebuild; robot_state_publisher keeps the one it started with.
RViz opens share/panhard_ros/views/panhard_ros.rviz. Drive sim_node with excitation_node or
demo.launch.py's scenario, or from your own nodes.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from panhard_ros.physics.parameters import load
from panhard_ros.resources import launch_vehicle_config, VEHICLE_LAUNCH_ARGUMENT
from panhard_ros.ros.launching import require_packages, stop_on_failure
from panhard_ros.ros.robot_model import urdf

LAUNCH_FILE = 'view.launch.py'


def nodes(context):
    """Resolve the config file and find the packages (or stop naming them), then the nodes."""
    config = launch_vehicle_config(LaunchConfiguration('config').perform(context), LAUNCH_FILE)
    vehicle, _ = load(config)
    rviz = IfCondition(LaunchConfiguration('rviz')).evaluate(context)
    needs = {'robot_state_publisher': 'it turns joint_states into TF: install '
                                      'ros-<distro>-robot-state-publisher'}
    if rviz:
        needs['rviz2'] = 'install ros-<distro>-rviz2, or launch with rviz:=false'
    require_packages(LAUNCH_FILE, needs)
    share = get_package_share_directory('panhard_ros')
    started = {
        'sim_node': Node(package='panhard_ros', executable='sim_node', name='sim_node',
                         output='screen', parameters=[config]),
        'robot_state_publisher': Node(
            package='robot_state_publisher', executable='robot_state_publisher',
            output='screen', parameters=[{'robot_description': urdf(vehicle)}]),
    }
    if rviz:
        started['rviz2'] = Node(package='rviz2', executable='rviz2', output='screen',
                                arguments=['-d', os.path.join(share, 'views', 'panhard_ros.rviz')])
    return [*started.values(), *stop_on_failure(LAUNCH_FILE, started)]


def generate_launch_description():
    """Declare the arguments and the nodes."""
    return LaunchDescription([
        DeclareLaunchArgument(VEHICLE_LAUNCH_ARGUMENT[0],
                              default_value=VEHICLE_LAUNCH_ARGUMENT[1],
                              description=VEHICLE_LAUNCH_ARGUMENT[2]),
        DeclareLaunchArgument('rviz', default_value='true', description='start RViz'),
        OpaqueFunction(function=nodes),
    ])
