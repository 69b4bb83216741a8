//! ROS 2 parameter files (`--params-file`): the rcl layout
//! ```yaml
//! /biopilot/pilot:          # fully qualified node name, or wildcards /** /*/pilot
//!   ros__parameters:
//!     mode: lockstep
//!     limits:               # nested maps flatten to dotted names: limits.collective
//!       collective: 0.3
//! ```
//! A key without a leading slash is taken as absolute (rcl does the same).
use std::path::Path;

use ros2_client::ParameterValue;
use yaml_rust2::Yaml;

use super::ros_args::{load_yaml, yaml_to_value};

/// Largest parameter file accepted (the shipped files are about 4 kB).
pub const MAX_PARAMS_FILE_BYTES: u64 = 1 << 20;

/// Parameters in a file that apply to the node `fq_name` (e.g. `/biopilot/pilot`),
/// in file order. Only a regular file of at most [`MAX_PARAMS_FILE_BYTES`] is read (a FIFO
/// or a device would block or never end; `model_file::read_untrusted`).
pub fn load(path: &Path, fq_name: &str) -> Result<Vec<(String, ParameterValue)>, String> {
    let text = crate::model_file::read_untrusted(path, MAX_PARAMS_FILE_BYTES)
        .map_err(|e| format!("--params-file {}: {e}", path.display()))?;
    parse(&text, fq_name).map_err(|e| format!("--params-file {}: {e}", path.display()))
}

pub fn parse(text: &str, fq_name: &str) -> Result<Vec<(String, ParameterValue)>, String> {
    let docs = load_yaml(text).map_err(|e| format!("not valid YAML: {e}"))?;
    let mut out = Vec::new();
    for doc in &docs {
        let Yaml::Hash(nodes) = doc else {
            return Err("top level must map node names to {ros__parameters: ...}".into());
        };
        for (key, body) in nodes {
            let Some(pattern) = key.as_str() else {
                return Err(format!("node key {key:?} is not a string"));
            };
            let Yaml::Hash(body) = body else {
                return Err(format!("{pattern}: expected a map with ros__parameters"));
            };
            let params = body
                .get(&Yaml::String("ros__parameters".into()))
                .ok_or_else(|| format!("{pattern}: missing ros__parameters"))?;
            if !node_matches(pattern, fq_name) {
                continue;
            }
            flatten("", params, &mut out).map_err(|e| format!("{pattern}: {e}"))?;
        }
    }
    Ok(out)
}

fn flatten(prefix: &str, y: &Yaml, out: &mut Vec<(String, ParameterValue)>) -> Result<(), String> {
    let Yaml::Hash(map) = y else {
        return Err("ros__parameters must be a map".into());
    };
    for (k, v) in map {
        let name = match k {
            Yaml::String(s) => s.clone(),
            Yaml::Integer(i) => i.to_string(),
            other => return Err(format!("parameter name {other:?} is not a string")),
        };
        let full = if prefix.is_empty() {
            name
        } else {
            format!("{prefix}.{name}")
        };
        match v {
            Yaml::Hash(_) => flatten(&full, v, out)?,
            _ => out.push((
                full.clone(),
                yaml_to_value(v).map_err(|e| format!("{full}: {e}"))?,
            )),
        }
    }
    Ok(())
}

/// rcl node-name matching: `*` is one name token, `**` any number of them.
pub fn node_matches(pattern: &str, fq_name: &str) -> bool {
    let pattern = pattern.strip_prefix('/').unwrap_or(pattern);
    let pat: Vec<&str> = pattern.split('/').collect();
    let name: Vec<&str> = fq_name.trim_start_matches('/').split('/').collect();
    fn go(p: &[&str], n: &[&str]) -> bool {
        match (p.first(), n.first()) {
            (None, None) => true,
            (Some(&"**"), _) => (0..=n.len()).any(|k| go(&p[1..], &n[k..])),
            (Some(&"*"), Some(_)) => go(&p[1..], &n[1..]),
            (Some(a), Some(b)) if a == b => go(&p[1..], &n[1..]),
            _ => false,
        }
    }
    go(&pat, &name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wildcards_match_like_rcl() {
        assert!(node_matches("/**", "/biopilot/pilot"));
        assert!(node_matches("/biopilot/pilot", "/biopilot/pilot"));
        assert!(node_matches("biopilot/pilot", "/biopilot/pilot"));
        assert!(node_matches("/*/pilot", "/biopilot/pilot"));
        assert!(node_matches("/**/pilot", "/a/b/pilot"));
        assert!(!node_matches("/pilot", "/biopilot/pilot"));
        assert!(!node_matches("/*/other", "/biopilot/pilot"));
    }

    #[test]
    fn flattens_nested_and_selects_node() {
        let text = "\
/**:
  ros__parameters:
    use_sim_time: false
/biopilot/pilot:
  ros__parameters:
    mode: lockstep
    dt: 0.002
    limits:
      collective: 0.3
/other:
  ros__parameters:
    mode: wall
";
        let p = parse(text, "/biopilot/pilot").unwrap();
        assert_eq!(
            p,
            vec![
                ("use_sim_time".into(), ParameterValue::Boolean(false)),
                ("mode".into(), ParameterValue::String("lockstep".into())),
                ("dt".into(), ParameterValue::Double(0.002)),
                ("limits.collective".into(), ParameterValue::Double(0.3)),
            ]
        );
    }

    #[test]
    fn malformed_files_are_explained() {
        assert!(parse("pilot: 3", "/pilot")
            .unwrap_err()
            .contains("ros__parameters"));
        assert!(parse("/pilot:\n  other: {}", "/pilot")
            .unwrap_err()
            .contains("missing ros__parameters"));
        assert!(parse("[1, 2]", "/pilot").unwrap_err().contains("top level"));
    }

    #[test]
    fn aliases_are_refused_before_any_expansion() {
        // Issue 17, reproducer 5: a 547-byte "billion laughs" file (9 levels of 9 aliases)
        // allocated ~4 GB in 5 s, even under another node's key.
        let mut text = String::from("/other:\n  ros__parameters:\n    a0: &a0 [lol]\n");
        for k in 1..10 {
            let refs = vec![format!("*a{}", k - 1); 9].join(", ");
            text.push_str(&format!("    a{k}: &a{k} [{refs}]\n"));
        }
        assert!(text.len() < 600, "{}", text.len());
        let e = parse(&text, "/biopilot/pilot").unwrap_err();
        assert!(e.contains("aliases") && e.contains("line 4"), "{e}");
        // Anchors alone are harmless and accepted.
        let p = parse("/**:\n  ros__parameters:\n    dt: &x 0.002\n", "/a").unwrap();
        assert_eq!(p, vec![("dt".into(), ParameterValue::Double(0.002))]);
    }

    #[test]
    fn deep_nesting_is_refused_and_a_bom_accepted() {
        let deep = format!(
            "/**:\n  ros__parameters:\n    x: {}1{}\n",
            "[".repeat(100),
            "]".repeat(100)
        );
        let e = parse(&deep, "/a").unwrap_err();
        assert!(e.contains("nested deeper"), "{e}");
        let p = parse("\u{feff}/**:\n  ros__parameters:\n    dt: 0.002\n", "/a").unwrap();
        assert_eq!(p.len(), 1);
    }
}
