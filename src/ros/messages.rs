//! Wire types of the topics `pilot_node` uses, as serde structs in the exact
//! field order of their ROS 2 `.msg` definitions (CDR serializes fields in
//! declaration order, with no names). `tests/node_messages.rs` checks each one
//! field for field against the parsed `.msg` files: `msg/biopilot_msgs/` for
//! ours, `tests/data/ros_msgs/` for the upstream ones.
//!
//! DDS type names follow rmw's mapping `pkg::msg::dds_::Type_`; RustDDS
//! matches topics by name even when the type name differs, so the type names
//! here are checked by the tests too.
use serde::{Deserialize, Serialize};

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// From ns since the epoch; saturates outside the i32 seconds range.
    pub fn from_nanos(ns: i64) -> Time {
        let sec = ns.div_euclid(1_000_000_000);
        let nanosec = ns.rem_euclid(1_000_000_000) as u32;
        Time {
            sec: sec.clamp(i32::MIN as i64, i32::MAX as i64) as i32,
            nanosec,
        }
    }

    pub fn to_nanos(self) -> i64 {
        self.sec as i64 * 1_000_000_000 + self.nanosec as i64
    }
}

/// `rosgraph_msgs/msg/Clock`: ROS time on `/clock` (`use_sim_time`, `ros::sim_clock`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Clock {
    pub clock: Time,
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// `geometry_msgs/msg/Accel`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Accel {
    pub linear: Vector3,
    pub angular: Vector3,
}

/// `geometry_msgs/msg/AccelStamped`: the node's input.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct AccelStamped {
    pub header: Header,
    pub accel: Accel,
}

impl AccelStamped {
    /// Channels in `step::ACCEL_CHANNELS` order.
    pub fn channels(&self) -> [f64; 6] {
        let (l, a) = (self.accel.linear, self.accel.angular);
        [l.x, l.y, l.z, a.x, a.y, a.z]
    }
}

/// `biopilot_msgs/msg/InceptorDeflection`: the node's output.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct InceptorDeflection {
    pub header: Header,
    pub collective: f64,
    pub cyclic_longitudinal: f64,
    pub cyclic_lateral: f64,
    pub input_stamp: Time,
    pub step: u64,
}

/// `biopilot_msgs/msg/PaoMargin`: the verdict at the current gearing, the unstable modes,
/// and the live PAO margins, one entry per (axis, method).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PaoMargin {
    pub header: Header,
    pub verdict: u8,
    pub level: u8,
    pub unstable_freq_hz: Vec<f64>,
    pub unstable_growth_rate: Vec<f64>,
    pub unstable_axis: Vec<String>,
    pub unstable_pao: Vec<bool>,
    pub axis: Vec<String>,
    pub method: Vec<String>,
    pub gain_margin: Vec<f64>,
    pub critical_freq_hz: Vec<f64>,
    pub phase_margin_deg: Vec<f64>,
    pub confidence: Vec<f64>,
    pub band_min_hz: Vec<f64>,
    pub band_max_hz: Vec<f64>,
    pub critical_outside_band: Vec<bool>,
}

impl PaoMargin {
    pub const VERDICT_UNKNOWN: u8 = 0;
    pub const VERDICT_STABLE: u8 = 1;
    pub const VERDICT_UNSTABLE_VEHICLE: u8 = 2;
    pub const VERDICT_UNSTABLE_PAO: u8 = 3;
    pub const LEVEL_OK: u8 = 0;
    pub const LEVEL_WARN: u8 = 1;
    pub const LEVEL_ERROR: u8 = 2;
}

/// `diagnostic_msgs/msg/KeyValue`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    pub key: String,
    pub value: String,
}

/// `diagnostic_msgs/msg/DiagnosticStatus`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    pub level: u8,
    pub name: String,
    pub message: String,
    pub hardware_id: String,
    pub values: Vec<KeyValue>,
}

impl DiagnosticStatus {
    pub const OK: u8 = 0;
    pub const WARN: u8 = 1;
    pub const ERROR: u8 = 2;
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/msg/DiagnosticArray`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    pub header: Header,
    pub status: Vec<DiagnosticStatus>,
}

/// `std_msgs/msg/MultiArrayDimension`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiArrayDimension {
    pub label: String,
    pub size: u32,
    pub stride: u32,
}

/// `std_msgs/msg/MultiArrayLayout`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiArrayLayout {
    pub dim: Vec<MultiArrayDimension>,
    pub data_offset: u32,
}

/// `std_msgs/msg/Float64MultiArray`: the vehicle's gearing on `/vehicle/gearing`
/// (`puma_node` publishes it, `pilot_node -p gearing_topic:=...` follows it).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Float64MultiArray {
    pub layout: MultiArrayLayout,
    pub data: Vec<f64>,
}

/// `std_msgs/msg/Empty`: the reset request (`reset_topic`). rmw gives an empty message one
/// `uint8` member, `structure_needs_at_least_one_member`, since IDL structs cannot be empty.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Empty {
    pub structure_needs_at_least_one_member: u8,
}

/// The label of the gearing array's one dimension: its four entries in order.
pub const GEARING_LABEL: &str = "collective,cyclic_longitudinal,cyclic_lateral,pedals";

/// Decodes a serialized DDS payload (2-byte representation identifier, 2 option bytes,
/// then CDR) into `M` exactly as the nodes' subscriptions do (ros2-client's
/// `SimpleDataReaderCdr` through RustDDS's CDR adapter). For the fuzz targets and their
/// proptest twin (`fuzz/`, `tests/fuzz_entry_points.rs`): a malformed payload is an error,
/// never a panic or an unbounded allocation.
pub fn decode_payload<M: serde::de::DeserializeOwned>(payload: &[u8]) -> Result<M, String> {
    use rustdds::serialization::deserialize_from_cdr_with_rep_id;
    use rustdds::RepresentationIdentifier;
    if payload.len() < 4 {
        return Err(format!("payload of {} bytes has no header", payload.len()));
    }
    let rep = RepresentationIdentifier::from_bytes(&payload[..2]).map_err(|e| e.to_string())?;
    deserialize_from_cdr_with_rep_id::<M>(&payload[4..], rep)
        .map(|(m, _)| m)
        .map_err(|e| format!("{e:?}"))
}

/// A message type's ROS package and name.
pub trait RosType {
    const PACKAGE: &'static str;
    const NAME: &'static str;

    /// The DDS type name rmw uses, e.g. `geometry_msgs::msg::dds_::AccelStamped_`.
    fn dds_type_name() -> String {
        format!("{}::msg::dds_::{}_", Self::PACKAGE, Self::NAME)
    }

    fn ros_type_name() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }
}

macro_rules! ros_type {
    ($t:ty, $pkg:literal, $name:literal) => {
        impl RosType for $t {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
        }
    };
}

ros_type!(Time, "builtin_interfaces", "Time");
ros_type!(Clock, "rosgraph_msgs", "Clock");
ros_type!(Header, "std_msgs", "Header");
ros_type!(Vector3, "geometry_msgs", "Vector3");
ros_type!(Accel, "geometry_msgs", "Accel");
ros_type!(AccelStamped, "geometry_msgs", "AccelStamped");
ros_type!(InceptorDeflection, "biopilot_msgs", "InceptorDeflection");
ros_type!(PaoMargin, "biopilot_msgs", "PaoMargin");
ros_type!(MultiArrayDimension, "std_msgs", "MultiArrayDimension");
ros_type!(MultiArrayLayout, "std_msgs", "MultiArrayLayout");
ros_type!(Float64MultiArray, "std_msgs", "Float64MultiArray");
ros_type!(Empty, "std_msgs", "Empty");
ros_type!(KeyValue, "diagnostic_msgs", "KeyValue");
ros_type!(DiagnosticStatus, "diagnostic_msgs", "DiagnosticStatus");
ros_type!(DiagnosticArray, "diagnostic_msgs", "DiagnosticArray");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_round_trips_and_handles_negative() {
        for ns in [
            0i64,
            1,
            999_999_999,
            1_000_000_000,
            1_765_000_000_123_456_789,
            -1,
        ] {
            assert_eq!(Time::from_nanos(ns).to_nanos(), ns);
        }
        assert_eq!(
            Time::from_nanos(-1),
            Time {
                sec: -1,
                nanosec: 999_999_999
            }
        );
    }

    #[test]
    fn dds_type_names_follow_rmw_mapping() {
        assert_eq!(
            AccelStamped::dds_type_name(),
            "geometry_msgs::msg::dds_::AccelStamped_"
        );
        assert_eq!(
            InceptorDeflection::ros_type_name(),
            "biopilot_msgs/msg/InceptorDeflection"
        );
    }
}
