//! ROS 2 `ros2msg` schemas of every type the nodes record or show live: the `.msg` text of
//! the type followed by each type it uses, as rosbag2 writes them into MCAP files (and as
//! Foxglove, `mcap-ros2-support` and `rosbags` read them). The texts are the checked ones:
//! `msg/biopilot_msgs/` for ours and `tests/data/ros_msgs/` for the upstream ones, which
//! `tests/node_messages.rs` compares field for field with the Rust wire types.
use super::messages::RosType;

/// (`pkg/Name`, `.msg` text) of every known type.
const DEFS: &[(&str, &str)] = &[
    (
        "builtin_interfaces/Time",
        include_str!("../../tests/data/ros_msgs/builtin_interfaces/Time.msg"),
    ),
    (
        "std_msgs/Header",
        include_str!("../../tests/data/ros_msgs/std_msgs/Header.msg"),
    ),
    (
        "std_msgs/MultiArrayDimension",
        include_str!("../../tests/data/ros_msgs/std_msgs/MultiArrayDimension.msg"),
    ),
    (
        "std_msgs/MultiArrayLayout",
        include_str!("../../tests/data/ros_msgs/std_msgs/MultiArrayLayout.msg"),
    ),
    (
        "std_msgs/Float64MultiArray",
        include_str!("../../tests/data/ros_msgs/std_msgs/Float64MultiArray.msg"),
    ),
    (
        "geometry_msgs/Vector3",
        include_str!("../../tests/data/ros_msgs/geometry_msgs/Vector3.msg"),
    ),
    (
        "geometry_msgs/Accel",
        include_str!("../../tests/data/ros_msgs/geometry_msgs/Accel.msg"),
    ),
    (
        "geometry_msgs/AccelStamped",
        include_str!("../../tests/data/ros_msgs/geometry_msgs/AccelStamped.msg"),
    ),
    (
        "diagnostic_msgs/KeyValue",
        include_str!("../../tests/data/ros_msgs/diagnostic_msgs/KeyValue.msg"),
    ),
    (
        "diagnostic_msgs/DiagnosticStatus",
        include_str!("../../tests/data/ros_msgs/diagnostic_msgs/DiagnosticStatus.msg"),
    ),
    (
        "diagnostic_msgs/DiagnosticArray",
        include_str!("../../tests/data/ros_msgs/diagnostic_msgs/DiagnosticArray.msg"),
    ),
    (
        "rcl_interfaces/Log",
        include_str!("../../tests/data/ros_msgs/rcl_interfaces/Log.msg"),
    ),
    (
        "biopilot_msgs/InceptorDeflection",
        include_str!("../../msg/biopilot_msgs/msg/InceptorDeflection.msg"),
    ),
    (
        "biopilot_msgs/PaoMargin",
        include_str!("../../msg/biopilot_msgs/msg/PaoMargin.msg"),
    ),
    (
        "biopilot_msgs/Gearing",
        include_str!("../../msg/biopilot_msgs/msg/Gearing.msg"),
    ),
    (
        "biopilot_msgs/PaoAxisMargin",
        include_str!("../../msg/biopilot_msgs/msg/PaoAxisMargin.msg"),
    ),
    (
        "biopilot_msgs/PaoMarginAxes",
        include_str!("../../msg/biopilot_msgs/msg/PaoMarginAxes.msg"),
    ),
];

const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring",
];

/// The `.msg` text of `pkg/Name`, if known.
pub fn definition(name: &str) -> Option<&'static str> {
    DEFS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The complex types a definition uses, as `pkg/Name` (same-package names completed),
/// in order of first use.
pub fn dependencies(pkg: &str, text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        let Some(ty) = line.split_whitespace().next() else {
            continue;
        };
        // Constants (`byte OK=0`) have a primitive type, so they fall out below.
        let base = ty.split(['[', '<']).next().unwrap_or(ty);
        if PRIMITIVES.contains(&base) {
            continue;
        }
        let full = if base.contains('/') {
            base.replace("/msg/", "/")
        } else {
            format!("{pkg}/{base}")
        };
        if !out.contains(&full) {
            out.push(full);
        }
    }
    out
}

/// The `ros2msg` schema of `pkg/Name`: its definition, then every type it uses
/// (depth first, each once) after a line of 80 `=` and `MSG: pkg/Name`.
pub fn ros2msg_by_name(name: &str) -> Result<String, String> {
    let root = definition(name).ok_or_else(|| format!("no ros2msg definition for {name}"))?;
    let mut text = root.trim_end().to_string();
    text.push('\n');
    let mut seen = vec![name.to_string()];
    let mut stack = deps_of(name, root);
    stack.reverse();
    while let Some(dep) = stack.pop() {
        if seen.contains(&dep) {
            continue;
        }
        let def = definition(&dep)
            .ok_or_else(|| format!("{name} uses {dep}, which has no definition"))?;
        text.push_str(&"=".repeat(80));
        text.push_str(&format!("\nMSG: {dep}\n"));
        text.push_str(def.trim_end());
        text.push('\n');
        let mut more = deps_of(&dep, def);
        more.reverse();
        stack.extend(more);
        seen.push(dep);
    }
    Ok(text)
}

fn deps_of(name: &str, text: &str) -> Vec<String> {
    let pkg = name.split('/').next().unwrap_or("");
    dependencies(pkg, text)
}

/// The schema of a wire type (its table entry must exist: a test checks every recorded type).
pub fn ros2msg<M: RosType>() -> Result<String, String> {
    ros2msg_by_name(&format!("{}/{}", M::PACKAGE, M::NAME))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dependencies_complete_same_package_names_and_skip_constants() {
        let d = dependencies(
            "diagnostic_msgs",
            "byte OK=0\nbyte level\nKeyValue[] values\nstd_msgs/Header header\n",
        );
        assert_eq!(d, vec!["diagnostic_msgs/KeyValue", "std_msgs/Header"]);
    }

    #[test]
    fn every_definition_resolves() {
        for (name, _) in DEFS {
            let s = ros2msg_by_name(name).unwrap();
            assert!(!s.is_empty());
        }
    }

    #[test]
    fn accel_stamped_lists_each_dependency_once_after_a_separator() {
        let s = ros2msg_by_name("geometry_msgs/AccelStamped").unwrap();
        let msgs: Vec<&str> = s.lines().filter(|l| l.starts_with("MSG: ")).collect();
        assert_eq!(
            msgs,
            vec![
                "MSG: std_msgs/Header",
                "MSG: builtin_interfaces/Time",
                "MSG: geometry_msgs/Accel",
                "MSG: geometry_msgs/Vector3"
            ]
        );
        assert_eq!(s.matches(&"=".repeat(80)).count(), 4);
        assert!(s.starts_with("std_msgs/Header header"));
    }

    #[test]
    fn unknown_types_are_named() {
        let e = ros2msg_by_name("foo_msgs/Bar").unwrap_err();
        assert!(e.contains("foo_msgs/Bar"), "{e}");
    }
}
