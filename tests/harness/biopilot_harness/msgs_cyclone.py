"""ROS 2 message types as Cyclone DDS IDL structs, named as rmw names them.

Field order and types follow the .msg definitions (msg/biopilot_msgs and the
upstream ones transcribed in tests/data/ros_msgs); a unit test checks them.
"""
from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int32, sequence, uint8, uint32, uint64


def dds_name(pkg: str, name: str) -> str:
    return f"{pkg}::msg::dds_::{name}_"


@dataclass
class Time(IdlStruct, typename=dds_name("builtin_interfaces", "Time")):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Clock(IdlStruct, typename=dds_name("rosgraph_msgs", "Clock")):
    clock: Time = field(default_factory=Time)


@dataclass
class Empty(IdlStruct, typename=dds_name("std_msgs", "Empty")):
    # ROS 2 gives an empty message one uint8 member (rosidl's structure_needs_at_least_one_member).
    structure_needs_at_least_one_member: uint8 = 0


@dataclass
class Header(IdlStruct, typename=dds_name("std_msgs", "Header")):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class Vector3(IdlStruct, typename=dds_name("geometry_msgs", "Vector3")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Accel(IdlStruct, typename=dds_name("geometry_msgs", "Accel")):
    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass
class AccelStamped(IdlStruct, typename=dds_name("geometry_msgs", "AccelStamped")):
    header: Header = field(default_factory=Header)
    accel: Accel = field(default_factory=Accel)


@dataclass
class InceptorDeflection(IdlStruct, typename=dds_name("biopilot_msgs", "InceptorDeflection")):
    header: Header = field(default_factory=Header)
    collective: float64 = 0.0
    cyclic_longitudinal: float64 = 0.0
    cyclic_lateral: float64 = 0.0
    input_stamp: Time = field(default_factory=Time)
    step: uint64 = 0


@dataclass
class KeyValue(IdlStruct, typename=dds_name("diagnostic_msgs", "KeyValue")):
    key: str = ""
    value: str = ""


@dataclass
class DiagnosticStatus(IdlStruct, typename=dds_name("diagnostic_msgs", "DiagnosticStatus")):
    level: uint8 = 0
    name: str = ""
    message: str = ""
    hardware_id: str = ""
    values: sequence[KeyValue] = field(default_factory=list)


@dataclass
class DiagnosticArray(IdlStruct, typename=dds_name("diagnostic_msgs", "DiagnosticArray")):
    header: Header = field(default_factory=Header)
    status: sequence[DiagnosticStatus] = field(default_factory=list)


@dataclass
class PaoMargin(IdlStruct, typename=dds_name("biopilot_msgs", "PaoMargin")):
    header: Header = field(default_factory=Header)
    verdict: uint8 = 0
    level: uint8 = 0
    unstable_freq_hz: sequence[float64] = field(default_factory=list)
    unstable_growth_rate: sequence[float64] = field(default_factory=list)
    unstable_axis: sequence[str] = field(default_factory=list)
    unstable_pao: sequence[bool] = field(default_factory=list)
    axis: sequence[str] = field(default_factory=list)
    method: sequence[str] = field(default_factory=list)
    gain_margin: sequence[float64] = field(default_factory=list)
    critical_freq_hz: sequence[float64] = field(default_factory=list)
    phase_margin_deg: sequence[float64] = field(default_factory=list)
    confidence: sequence[float64] = field(default_factory=list)
    band_min_hz: sequence[float64] = field(default_factory=list)
    band_max_hz: sequence[float64] = field(default_factory=list)
    critical_outside_band: sequence[bool] = field(default_factory=list)


# PaoMargin constants (msg/biopilot_msgs/msg/PaoMargin.msg).
VERDICT_UNKNOWN, VERDICT_STABLE, VERDICT_UNSTABLE_VEHICLE, VERDICT_UNSTABLE_PAO = 0, 1, 2, 3
LEVEL_OK, LEVEL_WARN, LEVEL_ERROR = 0, 1, 2


@dataclass
class MultiArrayDimension(IdlStruct, typename=dds_name("std_msgs", "MultiArrayDimension")):
    label: str = ""
    size: uint32 = 0
    stride: uint32 = 0


@dataclass
class MultiArrayLayout(IdlStruct, typename=dds_name("std_msgs", "MultiArrayLayout")):
    dim: sequence[MultiArrayDimension] = field(default_factory=list)
    data_offset: uint32 = 0


@dataclass
class Float64MultiArray(IdlStruct, typename=dds_name("std_msgs", "Float64MultiArray")):
    layout: MultiArrayLayout = field(default_factory=MultiArrayLayout)
    data: sequence[float64] = field(default_factory=list)
