//! The `biopilot-lti/1` model file: a state-space model as JSON.
//!
//! ```json
//! {"format": "biopilot-lti/1", "name": "...", "description": "...",
//!  "sample_time": null, "inputs": [{"name": "accel_z", "unit": "m/s^2"}],
//!  "outputs": [...], "states": ["..."] (optional),
//!  "a": [[...]], "b": [[...]], "c": [[...]], "d": [[...]], "metadata": {}}
//! ```
//! Matrices are row-major nested arrays. `sample_time` is null for continuous
//! models, the step in seconds for discrete ones. Extra keys are allowed and kept.
use std::path::{Path, PathBuf};

use faer::Mat;
use serde_json::{Map, Value};
use thiserror::Error;

use crate::lti::{port, LtiError, Port, StateSpace, TimeDomain};

pub const FORMAT: &str = "biopilot-lti/1";

/// Largest model file accepted (a 2000-state dense model is about 80 MB of JSON).
pub const MAX_MODEL_FILE_BYTES: u64 = 256 << 20;

/// Reads a file that arrives from a user or a lab share and may be anything: only a
/// regular file is read (a FIFO or a device given as a path would block start-up forever
/// or never end, issue 17), of at most `max_bytes`, as UTF-8. The open does not block (it
/// is `O_NONBLOCK`, checked with `fstat` on the open file, so a swap between check and open
/// is harmless). A UTF-8 byte-order mark is dropped; a UTF-16/32 one is named.
pub fn read_untrusted(path: &Path, max_bytes: u64) -> Result<String, String> {
    use std::io::Read;
    use std::os::unix::fs::OpenOptionsExt;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| format!("cannot read: {e}"))?;
    let meta = file.metadata().map_err(|e| format!("cannot read: {e}"))?;
    if !meta.is_file() {
        let kind = {
            use std::os::unix::fs::FileTypeExt;
            let t = meta.file_type();
            if t.is_dir() {
                "a directory"
            } else if t.is_fifo() {
                "a FIFO"
            } else if t.is_char_device() || t.is_block_device() {
                "a device"
            } else if t.is_socket() {
                "a socket"
            } else {
                "not a regular file"
            }
        };
        return Err(format!("is {kind}, expected a regular file"));
    }
    if meta.len() > max_bytes {
        return Err(format!(
            "is {} bytes, more than the {max_bytes} accepted",
            meta.len()
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // A file that grows while it is read is still cut at the limit.
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() as u64 > max_bytes {
        return Err(format!("is more than the {max_bytes} bytes accepted"));
    }
    decode_text(bytes)
}

/// UTF-8 text of a file's bytes, a UTF-8 byte-order mark dropped, others named.
pub fn decode_text(bytes: Vec<u8>) -> Result<String, String> {
    for (bom, name) in [
        (&[0x00, 0x00, 0xfe, 0xff][..], "UTF-32 BE"),
        (&[0xff, 0xfe, 0x00, 0x00][..], "UTF-32 LE"),
        (&[0xfe, 0xff][..], "UTF-16 BE"),
        (&[0xff, 0xfe][..], "UTF-16 LE"),
    ] {
        if bytes.starts_with(bom) {
            return Err(format!(
                "is {name} text (byte-order mark at the start); save it as UTF-8"
            ));
        }
    }
    let mut text = String::from_utf8(bytes).map_err(|e| {
        format!(
            "is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )
    })?;
    if text.starts_with('\u{feff}') {
        text.drain(..3);
    }
    Ok(text)
}

/// A JSON value that refuses duplicate object keys (serde_json's `Value` keeps the last
/// one silently: two `"a"` matrices in one file would load whichever came last).
struct StrictJson(Value);

impl<'de> serde::Deserialize<'de> for StrictJson {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(StrictJson)
    }
}

struct StrictVisitor;

impl<'de> serde::de::Visitor<'de> for StrictVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
        while let Some(StrictJson(v)) = seq.next_element()? {
            items.push(v);
        }
        Ok(Value::Array(items))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut obj = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if obj.contains_key(&key) {
                return Err(serde::de::Error::custom(format!("duplicate key \"{key}\"")));
            }
            let StrictJson(v) = map.next_value()?;
            obj.insert(key, v);
        }
        Ok(Value::Object(obj))
    }
}

/// Parses JSON text, refusing duplicate keys (the error names the key, line and column).
pub fn parse_json_strict(text: &str) -> Result<Value, serde_json::Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    serde_json::from_str::<StrictJson>(text).map(|s| s.0)
}

/// A load or save failure, naming the file and the field at fault.
#[derive(Debug, Error)]
#[error("{path}: {field}: {reason}")]
pub struct ModelFileError {
    pub path: String,
    pub field: String,
    pub reason: String,
}

/// A model with the descriptive fields of its file.
#[derive(Debug, Clone)]
pub struct ModelFile {
    pub name: String,
    pub description: String,
    pub model: StateSpace,
    pub metadata: Value,
    /// Keys the format does not define, preserved on save.
    pub extra: Map<String, Value>,
}

impl ModelFile {
    pub fn new(name: impl Into<String>, description: impl Into<String>, model: StateSpace) -> Self {
        ModelFile {
            name: name.into(),
            description: description.into(),
            model,
            metadata: Value::Object(Map::new()),
            extra: Map::new(),
        }
    }

    /// Reads and validates a file (a regular file of at most [`MAX_MODEL_FILE_BYTES`],
    /// see [`read_untrusted`]).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ModelFileError> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        let text = read_untrusted(path, MAX_MODEL_FILE_BYTES).map_err(|reason| ModelFileError {
            path: shown.clone(),
            field: "(file)".into(),
            reason,
        })?;
        Self::from_json_str(&text, &shown)
    }

    /// Parses and validates JSON text; `origin` names the source in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Self, ModelFileError> {
        let err = |field: &str, reason: String| ModelFileError {
            path: origin.to_string(),
            field: field.to_string(),
            reason,
        };
        let root =
            parse_json_strict(text).map_err(|e| err("(json)", format!("not valid JSON: {e}")))?;
        let Value::Object(mut obj) = root else {
            return Err(err("(root)", "expected a JSON object".into()));
        };
        let format = take_string(&mut obj, "format").map_err(|r| err("format", r))?;
        if format != FORMAT {
            return Err(err(
                "format",
                format!("expected \"{FORMAT}\", found \"{format}\""),
            ));
        }
        let name = take_string(&mut obj, "name").map_err(|r| err("name", r))?;
        let description =
            take_string(&mut obj, "description").map_err(|r| err("description", r))?;
        let domain = match obj.remove("sample_time") {
            None => {
                return Err(err(
                    "sample_time",
                    "missing (use null for a continuous model)".into(),
                ))
            }
            Some(Value::Null) => TimeDomain::Continuous,
            Some(v) => match v.as_f64() {
                Some(dt) if dt.is_finite() && dt > 0.0 => TimeDomain::Discrete { dt },
                _ => {
                    return Err(err(
                        "sample_time",
                        format!("expected null or a positive number of seconds, found {v}"),
                    ))
                }
            },
        };
        let inputs = take_ports(&mut obj, "inputs").map_err(|r| err("inputs", r))?;
        let outputs = take_ports(&mut obj, "outputs").map_err(|r| err("outputs", r))?;
        // Port names are checked before matrix shapes: a duplicated name is the clearer message.
        port::check_unique("inputs", &inputs).map_err(|e| err("inputs", e.to_string()))?;
        port::check_unique("outputs", &outputs).map_err(|e| err("outputs", e.to_string()))?;
        let states = match obj.remove("states") {
            None | Some(Value::Null) => None,
            Some(Value::Array(items)) => Some(
                items
                    .into_iter()
                    .enumerate()
                    .map(|(i, v)| match v {
                        Value::String(s) => Ok(s),
                        other => Err(err(
                            &format!("states[{i}]"),
                            format!("expected a string, found {other}"),
                        )),
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            ),
            Some(other) => {
                return Err(err(
                    "states",
                    format!("expected an array of names, found {other}"),
                ))
            }
        };
        let a = take_matrix(&mut obj, "a").map_err(|(f, r)| err(&f, r))?;
        let n = a.rows;
        if a.cols != n {
            return Err(err(
                "a",
                format!("must be square, is {}x{}", a.rows, a.cols),
            ));
        }
        let (m, p) = (inputs.len(), outputs.len());
        let b = take_matrix(&mut obj, "b").map_err(|(f, r)| err(&f, r))?;
        let c = take_matrix(&mut obj, "c").map_err(|(f, r)| err(&f, r))?;
        let d = take_matrix(&mut obj, "d").map_err(|(f, r)| err(&f, r))?;
        for (field, mat, rows, cols) in [("b", &b, n, m), ("c", &c, p, n), ("d", &d, p, m)] {
            // An empty nested array cannot carry a column count; accept [] for 0 rows.
            let ok = mat.rows == rows && (mat.cols == cols || rows == 0);
            if !ok {
                return Err(err(
                    field,
                    format!(
                        "expected {rows}x{cols} (states {n}, inputs {m}, outputs {p}), found {}x{}",
                        mat.rows, mat.cols
                    ),
                ));
            }
        }
        let metadata = match obj.remove("metadata") {
            None => Value::Object(Map::new()),
            Some(v @ Value::Object(_)) => v,
            Some(other) => {
                return Err(err(
                    "metadata",
                    format!("expected an object, found {other}"),
                ))
            }
        };
        let model = StateSpace::new(
            a.to_mat(n, n),
            b.to_mat(n, m),
            c.to_mat(p, n),
            d.to_mat(p, m),
            inputs,
            outputs,
            domain,
        )
        .map_err(|e| lti_err(origin, e))?;
        let model = match states {
            Some(s) => model
                .with_state_names(s)
                .map_err(|e| err("states", e.to_string()))?,
            None => model,
        };
        Ok(ModelFile {
            name,
            description,
            model,
            metadata,
            extra: obj,
        })
    }

    /// The file's JSON value.
    pub fn to_json(&self) -> Value {
        let m = &self.model;
        let mut obj = self.extra.clone();
        obj.insert("format".into(), FORMAT.into());
        obj.insert("name".into(), self.name.clone().into());
        obj.insert("description".into(), self.description.clone().into());
        obj.insert(
            "sample_time".into(),
            m.sample_time().map(Value::from).unwrap_or(Value::Null),
        );
        let ports = |ps: &[Port]| -> Value {
            Value::Array(
                ps.iter()
                    .map(|p| serde_json::json!({"name": p.name, "unit": p.unit}))
                    .collect(),
            )
        };
        obj.insert("inputs".into(), ports(m.inputs()));
        obj.insert("outputs".into(), ports(m.outputs()));
        if let Some(s) = m.state_names() {
            obj.insert("states".into(), s.to_vec().into());
        }
        for (k, mat) in [("a", m.a()), ("b", m.b()), ("c", m.c()), ("d", m.d())] {
            obj.insert(k.into(), matrix_json(mat));
        }
        obj.insert("metadata".into(), self.metadata.clone());
        Value::Object(obj)
    }

    /// Writes atomically: a temporary file in the same folder, then a rename.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), ModelFileError> {
        let text =
            serde_json::to_string_pretty(&self.to_json()).expect("JSON values always serialize");
        write_atomic(path.as_ref(), text.as_bytes()).map_err(|e| ModelFileError {
            path: path.as_ref().display().to_string(),
            field: "(file)".into(),
            reason: format!("cannot write: {e}"),
        })
    }
}

/// Writes `bytes` to a sibling temporary file, syncs it, and renames it over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    let file_name = path.file_name().ok_or_else(|| {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, "path has no file name")
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        file_name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn lti_err(origin: &str, e: LtiError) -> ModelFileError {
    let field = match &e {
        LtiError::Dimension { what, .. } | LtiError::NonFinite { what, .. } => what.clone(),
        LtiError::PortName { side, .. } => side.clone(),
        _ => "(model)".into(),
    };
    ModelFileError {
        path: origin.into(),
        field,
        reason: e.to_string(),
    }
}

fn take_string(obj: &mut Map<String, Value>, key: &str) -> Result<String, String> {
    match obj.remove(key) {
        Some(Value::String(s)) => Ok(s),
        Some(other) => Err(format!("expected a string, found {other}")),
        None => Err("missing".into()),
    }
}

fn take_ports(obj: &mut Map<String, Value>, key: &str) -> Result<Vec<Port>, String> {
    let Some(v) = obj.remove(key) else {
        return Err("missing".into());
    };
    let Value::Array(items) = v else {
        return Err(format!(
            "expected an array of {{\"name\", \"unit\"}} objects, found {v}"
        ));
    };
    items
        .into_iter()
        .enumerate()
        .map(|(i, item)| {
            let name = item.get("name").and_then(Value::as_str);
            let unit = item.get("unit").and_then(Value::as_str);
            match (name, unit) {
                (Some(n), Some(u)) => Ok(Port::new(n, u)),
                _ => Err(format!(
                    "entry {i}: expected {{\"name\": string, \"unit\": string}}, found {item}"
                )),
            }
        })
        .collect()
}

struct RawMatrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl RawMatrix {
    fn to_mat(&self, rows: usize, cols: usize) -> Mat<f64> {
        if self.rows == 0 {
            return Mat::zeros(rows, cols);
        }
        Mat::from_fn(rows, cols, |i, j| self.data[i * self.cols + j])
    }
}

fn take_matrix(obj: &mut Map<String, Value>, key: &str) -> Result<RawMatrix, (String, String)> {
    let v = obj
        .remove(key)
        .ok_or_else(|| (key.to_string(), "missing".to_string()))?;
    let Value::Array(rows) = v else {
        return Err((key.into(), format!("expected an array of rows, found {v}")));
    };
    let mut data = Vec::new();
    let mut cols = None;
    let n_rows = rows.len();
    for (i, row) in rows.into_iter().enumerate() {
        let Value::Array(items) = row else {
            return Err((
                format!("{key}[{i}]"),
                format!("expected an array of numbers, found {row}"),
            ));
        };
        match cols {
            None => cols = Some(items.len()),
            Some(c) if c != items.len() => {
                return Err((
                    format!("{key}[{i}]"),
                    format!("row has {} entries, row 0 has {c}", items.len()),
                ))
            }
            _ => {}
        }
        for (j, x) in items.into_iter().enumerate() {
            match x.as_f64() {
                Some(f) if f.is_finite() => data.push(f),
                _ => {
                    return Err((
                        format!("{key}[{i}][{j}]"),
                        format!("expected a finite number, found {x}"),
                    ))
                }
            }
        }
    }
    Ok(RawMatrix {
        rows: n_rows,
        cols: cols.unwrap_or(0),
        data,
    })
}

fn matrix_json(m: &Mat<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| Value::from(m[(i, j)])).collect()))
            .collect(),
    )
}
