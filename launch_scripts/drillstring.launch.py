"""ROS 2 launch file for hosts with launch_ros (not installable from PyPI
here): `ros2 launch drillstring_sim drillstring.launch.py params:=FILE`."""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    share = get_package_share_directory("drillstring_sim")
    default = os.path.join(share, "params", "default.yaml")
    return LaunchDescription([
        DeclareLaunchArgument("params", default_value=default, description="params YAML file"),
        DeclareLaunchArgument("namespace", default_value="drillstring"),
        DeclareLaunchArgument("record", default_value="false", description="record a rosbag2 MCAP bag"),
        Node(
            package="drillstring_sim",
            executable="drillstring_node",
            name="drillstring_sim",
            namespace=LaunchConfiguration("namespace"),
            parameters=[LaunchConfiguration("params"), {"node.record": LaunchConfiguration("record")}],
            output="screen",
        ),
    ])
