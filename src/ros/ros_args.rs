//! The ROS 2 command line (`--ros-args ... [--]`), parsed by the node itself
//! since ros2-client does not: `-p name:=value`, `--params-file FILE`,
//! `-r from:=to` (also `node:from:=to`), `-r __ns:=/ns`, `-r __node:=name`.
//! Values are YAML scalars or flow sequences, as `ros2 run` reads them.
use std::path::PathBuf;

use ros2_client::ParameterValue;
use yaml_rust2::parser::{Event, Parser};
use yaml_rust2::{Yaml, YamlLoader};

/// Deepest nesting of maps and sequences accepted in parameter YAML (the rcl layout needs
/// about 4; the bound keeps recursion in parsing, flattening and dropping small).
pub const MAX_YAML_DEPTH: usize = 64;

/// Most YAML events (scalars, starts, ends) accepted in one text: about ten times a
/// parameter file of every parameter of both nodes with long arrays.
pub const MAX_YAML_EVENTS: usize = 1_000_000;

/// Parses YAML for parameters, after a pass over its events that refuses what could make
/// a small text expensive: aliases (`*name`: a 547-byte "billion laughs" file expanded to
/// ~4 GB, issue 17; rcl's parameter parser refuses aliases too), nesting deeper than
/// [`MAX_YAML_DEPTH`], more than [`MAX_YAML_EVENTS`] events. A leading UTF-8 byte-order
/// mark is accepted (YAML 1.2 allows it).
pub fn load_yaml(text: &str) -> Result<Vec<Yaml>, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut parser = Parser::new_from_str(text);
    let (mut depth, mut events) = (0usize, 0usize);
    loop {
        let (event, mark) = parser.next_token().map_err(|e| e.to_string())?;
        events += 1;
        match event {
            Event::StreamEnd => break,
            Event::Alias(_) => {
                return Err(format!(
                    "line {} column {}: YAML aliases (*name) are not supported in parameters \
                     (rcl refuses them too); write the value out",
                    mark.line(),
                    mark.col() + 1
                ))
            }
            Event::SequenceStart(..) | Event::MappingStart(..) => {
                depth += 1;
                if depth > MAX_YAML_DEPTH {
                    return Err(format!(
                        "line {}: nested deeper than {MAX_YAML_DEPTH} levels",
                        mark.line()
                    ));
                }
            }
            Event::SequenceEnd | Event::MappingEnd => depth = depth.saturating_sub(1),
            _ => {}
        }
        if events > MAX_YAML_EVENTS {
            return Err(format!("more than {MAX_YAML_EVENTS} YAML nodes"));
        }
    }
    YamlLoader::load_from_str(text).map_err(|e| e.to_string())
}

/// What the command line asked for.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// `-p` overrides, in order (later wins).
    pub params: Vec<(String, ParameterValue)>,
    pub params_files: Vec<PathBuf>,
    /// Topic remaps (from, to), for this node or for all nodes.
    pub remaps: Vec<(String, String)>,
    pub namespace: Option<String>,
    pub node_name: Option<String>,
    /// `--enclave` / `-e`: the SROS2 enclave (`ros::security`).
    pub enclave: Option<String>,
    /// `--log-level` and similar options accepted but not acted on.
    pub ignored: Vec<String>,
    pub help: bool,
}

/// A command-line error, phrased for the user.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("command line: {0}")]
pub struct ArgsError(pub String);

/// Parses `argv` without the program name. `node_name` is the default name,
/// used to select node-prefixed remaps (`pilot:from:=to`).
pub fn parse(args: &[String], default_node_name: &str) -> Result<RosArgs, ArgsError> {
    let mut out = RosArgs::default();
    let mut it = args.iter().peekable();
    let mut in_ros = false;
    let mut node_remaps = Vec::new();
    while let Some(a) = it.next() {
        if !in_ros {
            match a.as_str() {
                "--ros-args" => in_ros = true,
                "-h" | "--help" => out.help = true,
                other => {
                    return Err(ArgsError(format!(
                        "unexpected argument \"{other}\" (node options go after --ros-args, e.g. \
                         --ros-args -p mode:=lockstep)"
                    )))
                }
            }
            continue;
        }
        let mut value_of = |flag: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| ArgsError(format!("{flag} needs a value")))
        };
        match a.as_str() {
            "--" => in_ros = false,
            "--ros-args" => {}
            "-p" | "--param" => {
                let kv = value_of(a)?;
                let (k, v) = split_assign(&kv, a)?;
                out.params.push((k.to_string(), parse_value(v, k)?));
            }
            "--params-file" => out.params_files.push(PathBuf::from(value_of(a)?)),
            "-r" | "--remap" => {
                let kv = value_of(a)?;
                let (k, v) = split_assign(&kv, a)?;
                node_remaps.push((k.to_string(), v.to_string()));
            }
            "-e" | "--enclave" => out.enclave = Some(value_of(a)?),
            "--log-level" | "--log-config-file" => {
                let v = value_of(a)?;
                out.ignored.push(format!("{a} {v}"));
            }
            "--disable-rosout-logs"
            | "--enable-rosout-logs"
            | "--disable-stdout-logs"
            | "--enable-stdout-logs"
            | "--disable-external-lib-logs" => out.ignored.push(a.clone()),
            // ROS 1 style bare remaps are still accepted by rcl.
            other if other.contains(":=") => {
                let (k, v) = split_assign(other, "remap")?;
                node_remaps.push((k.to_string(), v.to_string()));
            }
            other => {
                return Err(ArgsError(format!(
                    "unknown ROS argument \"{other}\" (supported: -p, --params-file, -r, \
                     --log-level)"
                )))
            }
        }
    }
    for (from, to) in node_remaps {
        // `node:from:=to` applies only to the node of that name.
        let (target, from) = match from.split_once(':') {
            Some((node, rest)) if !node.starts_with('/') && !rest.is_empty() => {
                (Some(node.to_string()), rest.to_string())
            }
            _ => (None, from),
        };
        if let Some(t) = &target {
            if t != default_node_name {
                continue;
            }
        }
        match from.as_str() {
            "__ns" => out.namespace = Some(check_namespace(&to)?),
            "__node" | "__name" => out.node_name = Some(check_base_name(&to, "__node")?),
            _ => {
                if from.is_empty() || to.is_empty() {
                    return Err(ArgsError(format!("remap \"{from}:={to}\" is empty")));
                }
                out.remaps.push((from, to))
            }
        }
    }
    Ok(out)
}

fn split_assign<'a>(kv: &'a str, flag: &str) -> Result<(&'a str, &'a str), ArgsError> {
    kv.split_once(":=")
        .filter(|(k, _)| !k.is_empty())
        .ok_or_else(|| ArgsError(format!("{flag} expects name:=value, got \"{kv}\"")))
}

fn check_namespace(ns: &str) -> Result<String, ArgsError> {
    let ok = ns.starts_with('/') && ns[1..].split('/').all(|part| ns == "/" || is_token(part));
    if ok {
        Ok(ns.trim_end_matches('/').to_string()).map(|s| if s.is_empty() { "/".into() } else { s })
    } else {
        Err(ArgsError(format!(
            "__ns must be an absolute namespace like /sim/cockpit, got \"{ns}\""
        )))
    }
}

fn check_base_name(name: &str, what: &str) -> Result<String, ArgsError> {
    if is_token(name) {
        Ok(name.to_string())
    } else {
        Err(ArgsError(format!(
            "{what} must be letters, digits and underscores not starting with a digit, got \"{name}\""
        )))
    }
}

fn is_token(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Parses a parameter value as ROS does: a YAML scalar or flow sequence.
pub fn parse_value(text: &str, name: &str) -> Result<ParameterValue, ArgsError> {
    let docs = load_yaml(text)
        .map_err(|e| ArgsError(format!("parameter {name}: cannot parse \"{text}\": {e}")))?;
    match docs.into_iter().next() {
        None => Ok(ParameterValue::String(String::new())),
        Some(y) => yaml_to_value(&y).map_err(|e| ArgsError(format!("parameter {name}: {e}"))),
    }
}

/// A YAML node as a parameter value (scalars and homogeneous sequences).
pub fn yaml_to_value(y: &Yaml) -> Result<ParameterValue, String> {
    Ok(match y {
        Yaml::Boolean(b) => ParameterValue::Boolean(*b),
        Yaml::Integer(i) => ParameterValue::Integer(*i),
        Yaml::Real(_) => {
            ParameterValue::Double(y.as_f64().ok_or_else(|| format!("not a number: {y:?}"))?)
        }
        Yaml::String(s) => ParameterValue::String(s.clone()),
        Yaml::Null => ParameterValue::NotSet,
        Yaml::Array(items) => {
            if items.iter().all(|i| matches!(i, Yaml::Boolean(_))) {
                ParameterValue::BooleanArray(items.iter().filter_map(Yaml::as_bool).collect())
            } else if items.iter().all(|i| matches!(i, Yaml::Integer(_))) {
                ParameterValue::IntegerArray(items.iter().filter_map(Yaml::as_i64).collect())
            } else if items
                .iter()
                .all(|i| matches!(i, Yaml::Integer(_) | Yaml::Real(_)))
            {
                ParameterValue::DoubleArray(
                    items
                        .iter()
                        .map(|i| {
                            i.as_f64()
                                .or(i.as_i64().map(|v| v as f64))
                                .unwrap_or(f64::NAN)
                        })
                        .collect(),
                )
            } else if items.iter().all(|i| matches!(i, Yaml::String(_))) {
                ParameterValue::StringArray(
                    items
                        .iter()
                        .filter_map(|i| i.as_str().map(str::to_string))
                        .collect(),
                )
            } else {
                return Err("arrays must hold one type (bool, int, double or string)".into());
            }
        }
        other => return Err(format!("unsupported value {other:?}")),
    })
}

/// Resolves a topic name as rcl does: absolute names stay, `~/x` is under the
/// node's fully qualified name, relative names are under its namespace; then
/// the first remap whose resolved `from` equals it replaces it.
pub fn resolve_topic(
    name: &str,
    namespace: &str,
    node: &str,
    remaps: &[(String, String)],
) -> String {
    let resolve = |n: &str| -> String {
        let ns = namespace.trim_end_matches('/');
        if n.starts_with('/') {
            n.to_string()
        } else if let Some(rest) = n.strip_prefix("~/") {
            format!("{ns}/{node}/{rest}")
        } else if n == "~" {
            format!("{ns}/{node}")
        } else {
            format!("{ns}/{n}")
        }
    };
    let resolved = resolve(name);
    remaps
        .iter()
        .find(|(from, _)| resolve(from) == resolved)
        .map(|(_, to)| resolve(to))
        .unwrap_or(resolved)
}

#[cfg(test)]
mod tests {
    #[test]
    fn topic_resolution_and_remaps() {
        let r = vec![("accel".to_string(), "/sim/accel".to_string())];
        assert_eq!(
            resolve_topic("/cockpit/accel", "/biopilot", "pilot", &r),
            "/cockpit/accel"
        );
        assert_eq!(
            resolve_topic("accel", "/biopilot", "pilot", &r),
            "/sim/accel"
        );
        assert_eq!(
            resolve_topic("/biopilot/accel", "/biopilot", "pilot", &r),
            "/sim/accel"
        );
        assert_eq!(
            resolve_topic("~/out", "/biopilot", "pilot", &[]),
            "/biopilot/pilot/out"
        );
        assert_eq!(resolve_topic("out", "/", "pilot", &[]), "/out");
        let r = vec![("/cockpit/accel".to_string(), "rel".to_string())];
        assert_eq!(
            resolve_topic("/cockpit/accel", "/ns", "pilot", &r),
            "/ns/rel"
        );
    }

    use super::*;

    fn argv(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_string).collect()
    }

    #[test]
    fn parses_params_remaps_names() {
        let a = parse(
            &argv(
                "--ros-args -p mode:=lockstep -p step_hz:=500 -p dt:=0.002 -p use_sim_time:=true \
                 --params-file /tmp/p.yaml -r /cockpit/accel:=/sim/accel -r __ns:=/sim \
                 -r __node:=pilot2 --log-level debug",
            ),
            "pilot",
        )
        .unwrap();
        assert_eq!(
            a.params,
            vec![
                ("mode".into(), ParameterValue::String("lockstep".into())),
                ("step_hz".into(), ParameterValue::Integer(500)),
                ("dt".into(), ParameterValue::Double(0.002)),
                ("use_sim_time".into(), ParameterValue::Boolean(true)),
            ]
        );
        assert_eq!(a.params_files, vec![PathBuf::from("/tmp/p.yaml")]);
        assert_eq!(
            a.remaps,
            vec![("/cockpit/accel".into(), "/sim/accel".into())]
        );
        assert_eq!(a.namespace.as_deref(), Some("/sim"));
        assert_eq!(a.node_name.as_deref(), Some("pilot2"));
        assert_eq!(a.ignored, vec!["--log-level debug".to_string()]);
    }

    #[test]
    fn node_prefixed_remaps_apply_only_to_this_node() {
        let a = parse(
            &argv("--ros-args -r pilot:__ns:=/a -r other:__node:=x -r pilot:in:=out"),
            "pilot",
        )
        .unwrap();
        assert_eq!(a.namespace.as_deref(), Some("/a"));
        assert_eq!(a.node_name, None);
        assert_eq!(a.remaps, vec![("in".into(), "out".into())]);
    }

    #[test]
    fn arrays_and_strings() {
        assert_eq!(
            parse_value("[0.1, 2, 3.5]", "x").unwrap(),
            ParameterValue::DoubleArray(vec![0.1, 2.0, 3.5])
        );
        assert_eq!(
            parse_value("'123'", "x").unwrap(),
            ParameterValue::String("123".into())
        );
        assert_eq!(
            parse_value("", "x").unwrap(),
            ParameterValue::String(String::new())
        );
    }

    #[test]
    fn errors_name_the_problem() {
        let e = parse(&argv("--ros-args -p mode"), "pilot").unwrap_err();
        assert!(e.0.contains("name:=value"), "{e}");
        let e = parse(&argv("--ros-args -p"), "pilot").unwrap_err();
        assert!(e.0.contains("needs a value"), "{e}");
        let e = parse(&argv("--mode lockstep"), "pilot").unwrap_err();
        assert!(e.0.contains("--ros-args"), "{e}");
        let e = parse(&argv("--ros-args -r __ns:=relative"), "pilot").unwrap_err();
        assert!(e.0.contains("__ns"), "{e}");
        let e = parse(&argv("--ros-args --frobnicate"), "pilot").unwrap_err();
        assert!(e.0.contains("frobnicate"), "{e}");
    }

    #[test]
    fn double_dash_ends_ros_args() {
        let e = parse(&argv("--ros-args -p a:=1 -- extra"), "pilot").unwrap_err();
        assert!(e.0.contains("extra"));
    }
}
