"""Starts puma_node with a parameter file, a mode and a trim speed.

  ros2 launch launch-configs/puma_node.launch.py
  ros2 launch launch-configs/puma_node.launch.py mode:=lockstep speed_kt:=60

puma_node is a plain binary (not an ament package), so it is started with
ExecuteProcess; `puma_node` is looked up on PATH unless given.
"""
import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration

HERE = os.path.dirname(os.path.abspath(__file__))


def generate_launch_description():
    args = [
        DeclareLaunchArgument("puma_node", default_value="puma_node", description="puma_node executable"),
        DeclareLaunchArgument("params_file", default_value=os.path.join(HERE, "puma_node.params.yaml"),
                              description="ROS 2 parameter file"),
        DeclareLaunchArgument("mode", default_value="wall", description="wall | lockstep"),
        DeclareLaunchArgument("speed_kt", default_value="0.0", description="trim airspeed, kt"),
        DeclareLaunchArgument("namespace", default_value=LaunchConfiguration("ros_namespace", default="/"), description="node namespace"),
    ]
    node = ExecuteProcess(
        cmd=[LaunchConfiguration("puma_node"), "--ros-args",
             "-r", ["__ns:=", LaunchConfiguration("namespace")],
             "--params-file", LaunchConfiguration("params_file"),
             "-p", ["mode:=", LaunchConfiguration("mode")],
             "-p", ["speed_kt:=", LaunchConfiguration("speed_kt")]],
        output="screen",
        sigterm_timeout="5",
    )
    return LaunchDescription(args + [node])
