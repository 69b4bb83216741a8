//! The shipped layouts (`layouts/`) plot fields that exist: every Foxglove message path and
//! every PlotJuggler curve names a topic the nodes publish and a numeric field of its type,
//! resolved through the same `.msg` definitions the recordings carry as schemas.
use biopilot::ros::ros_schemas::definition;

/// The topics the layouts may use and their types.
const TOPICS: &[(&str, &str)] = &[
    ("/cockpit/accel", "geometry_msgs/AccelStamped"),
    ("/pilot/inceptors", "biopilot_msgs/InceptorDeflection"),
    ("/pilot/pao_margin_axes", "biopilot_msgs/PaoMarginAxes"),
    ("/vehicle/gearing_axes", "biopilot_msgs/Gearing"),
];

const NUMERIC: &[&str] = &[
    "float64", "float32", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64",
    "byte", "bool",
];

/// The type of `field` in `pkg/Name`, from its definition.
fn field_type(ty: &str, field: &str) -> Option<String> {
    let pkg = ty.split('/').next().unwrap();
    definition(ty)?.lines().find_map(|l| {
        let l = l.split('#').next().unwrap().trim();
        let mut it = l.split_whitespace();
        let (t, name) = (it.next()?, it.next()?);
        (name == field && !l.contains('=')).then(|| {
            if t.contains('/') || NUMERIC.contains(&t) || t == "string" {
                t.to_string()
            } else {
                format!("{pkg}/{t}")
            }
        })
    })
}

fn resolve(topic_and_fields: &[&str]) -> Result<String, String> {
    let (topic, fields) = topic_and_fields.split_first().ok_or("empty path")?;
    let mut ty = TOPICS
        .iter()
        .find(|(t, _)| t == topic)
        .map(|(_, ty)| ty.to_string())
        .ok_or_else(|| format!("{topic} is not a topic the nodes publish"))?;
    for f in fields {
        ty = field_type(&ty, f).ok_or_else(|| format!("{topic}: no field {f} in {ty}"))?;
    }
    if NUMERIC.contains(&ty.as_str()) {
        Ok(ty)
    } else {
        Err(format!("{topic}/{}: {ty} is not numeric", fields.join("/")))
    }
}

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("layouts")
}

#[test]
fn foxglove_plot_paths_exist() {
    let text = std::fs::read_to_string(root().join("biopilot.foxglove.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut n = 0;
    for (id, cfg) in v["configById"].as_object().unwrap() {
        if !id.starts_with("Plot!") {
            continue;
        }
        for p in cfg["paths"].as_array().unwrap() {
            let path = p["value"].as_str().unwrap();
            // Foxglove: /topic.field.field
            let (topic, rest) = path.split_once('.').unwrap();
            let mut parts = vec![topic];
            parts.extend(rest.split('.'));
            resolve(&parts).unwrap_or_else(|e| panic!("{id}: {path}: {e}"));
            n += 1;
        }
    }
    assert!(n >= 12, "{n} paths");
    // Every panel in the layout tree is configured.
    for id in ["DiagnosticSummary!health", "RosOut!log"] {
        assert!(text.contains(&format!("\"{id}\"")));
    }
}

#[test]
fn plotjuggler_curves_exist() {
    let text = std::fs::read_to_string(root().join("biopilot.plotjuggler.xml")).unwrap();
    let mut n = 0;
    for chunk in text.split("<curve name=\"").skip(1) {
        let name = chunk.split('"').next().unwrap();
        if name.starts_with("/diagnostics/") {
            // PlotJuggler's DiagnosticArray parser: /diagnostics/<status name>/<key>.
            let key = name.rsplit('/').next().unwrap();
            assert!(
                [
                    "step_time_us_p99",
                    "lateness_us_p99",
                    "overruns",
                    "media_dropped"
                ]
                .contains(&key),
                "{name}"
            );
            continue;
        }
        // PlotJuggler: /topic/field/field; the topic is the longest known prefix.
        let (topic, _) = TOPICS
            .iter()
            .find(|(t, _)| name.starts_with(&format!("{t}/")))
            .unwrap_or_else(|| panic!("{name}: unknown topic"));
        let rest = &name[topic.len() + 1..];
        let mut parts = vec![*topic];
        parts.extend(rest.split('/'));
        resolve(&parts).unwrap_or_else(|e| panic!("{name}: {e}"));
        n += 1;
    }
    assert!(n >= 14, "{n} curves");
}
