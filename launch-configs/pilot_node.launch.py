"""Starts pilot_node with a parameter file, a model and a mode.

  ros2 launch launch-configs/pilot_node.launch.py
  ros2 launch launch-configs/pilot_node.launch.py mode:=lockstep model:=/path/model.json

pilot_node is a plain binary (not an ament package), so it is started with
ExecuteProcess; `pilot_node` is looked up on PATH unless given.
"""
import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration

HERE = os.path.dirname(os.path.abspath(__file__))


def generate_launch_description():
    args = [
        DeclareLaunchArgument("pilot_node", default_value="pilot_node", description="pilot_node executable"),
        DeclareLaunchArgument("params_file", default_value=os.path.join(HERE, "pilot_node.params.yaml"),
                              description="ROS 2 parameter file"),
        DeclareLaunchArgument("model", default_value="",
                              description="biopilot-lti/1 model file ('' = embedded Mayo 1989 default)"),
        DeclareLaunchArgument("mode", default_value="wall", description="wall | lockstep"),
        DeclareLaunchArgument("namespace", default_value=LaunchConfiguration("ros_namespace", default="/"), description="node namespace"),
    ]
    node = ExecuteProcess(
        cmd=[LaunchConfiguration("pilot_node"), "--ros-args",
             "-r", ["__ns:=", LaunchConfiguration("namespace")],
             "--params-file", LaunchConfiguration("params_file"),
             "-p", ["model:=", LaunchConfiguration("model")],
             "-p", ["mode:=", LaunchConfiguration("mode")]],
        output="screen",
        sigterm_timeout="5",
    )
    return LaunchDescription(args + [node])
