"""Closes the rotorcraft-pilot loop: pilot_node (seat acceleration ->
inceptors) and puma_node (inceptors -> seat acceleration) on the same topics.

  ros2 launch launch-configs/pilot_puma.launch.py                 # both at 1 kHz, wall clock
  ros2 launch launch-configs/pilot_puma.launch.py mode:=lockstep  # deterministic, as fast as they go

In lockstep both inputs are made reliable (every sample must step its node)
and puma_node goes first: it publishes its initial trim state and repeats it
every lockstep.kick_period_s until pilot_node's first answer, so the start
order does not matter. Stamps then advance by dt per round trip.
The hover is open-loop unstable (the classical hover oscillation) and the
biodynamic pilot does not fly the aircraft: without a stabilizing input the
vehicle leaves its envelope after a while and puma_node stops it safely
(/diagnostics ERROR). Add an excitation with, e.g., excitation_type:=sweep.
"""
import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration

HERE = os.path.dirname(os.path.abspath(__file__))


def generate_launch_description():
    L = LaunchConfiguration
    args = [
        DeclareLaunchArgument("pilot_node", default_value="pilot_node"),
        DeclareLaunchArgument("puma_node", default_value="puma_node"),
        DeclareLaunchArgument("pilot_params", default_value=os.path.join(HERE, "pilot_node.params.yaml")),
        DeclareLaunchArgument("puma_params", default_value=os.path.join(HERE, "puma_node.params.yaml")),
        DeclareLaunchArgument("model", default_value="", description="pilot model ('' = embedded default)"),
        DeclareLaunchArgument("mode", default_value="wall", description="wall | lockstep (both nodes)"),
        DeclareLaunchArgument("speed_kt", default_value="0.0"),
        DeclareLaunchArgument("input_reliability", default_value="best_effort",
                              description="both inputs; use reliable with mode:=lockstep"),
        DeclareLaunchArgument("excitation_type", default_value="none"),
        DeclareLaunchArgument("excitation_channel", default_value="collective"),
        DeclareLaunchArgument("excitation_amplitude", default_value="0.0"),
        DeclareLaunchArgument("namespace", default_value=LaunchConfiguration("ros_namespace", default="/")),
    ]
    common = ["-r", ["__ns:=", L("namespace")], "-p", ["mode:=", L("mode")],
              "-p", ["qos.input.reliability:=", L("input_reliability")]]
    pilot = ExecuteProcess(
        cmd=[L("pilot_node"), "--ros-args", "--params-file", L("pilot_params")] + common
        + ["-p", ["model:=", L("model")]],
        output="screen", sigterm_timeout="5")
    puma = ExecuteProcess(
        cmd=[L("puma_node"), "--ros-args", "--params-file", L("puma_params")] + common
        + ["-p", ["speed_kt:=", L("speed_kt")],
           "-p", ["excitation.type:=", L("excitation_type")],
           "-p", ["excitation.channel:=", L("excitation_channel")],
           "-p", ["excitation.amplitude:=", L("excitation_amplitude")]],
        output="screen", sigterm_timeout="5")
    return LaunchDescription(args + [pilot, puma])
