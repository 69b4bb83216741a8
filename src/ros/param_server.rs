//! The six `rcl_interfaces` parameter services (`list_parameters`, `get_parameters`,
//! `get_parameter_types`, `describe_parameters`, `set_parameters`,
//! `set_parameters_atomically`) served so that `ros2 param` works with every RMW (issue 19).
//!
//! Why not ros2-client's built-in servers: ros2-client 0.12.1 creates them with one fixed
//! service mapping (`ServiceMapping::Enhanced`, `node.rs` line 658, `//TODO: parameterize`),
//! which is what rmw_fastrtps (and rmw_connextdds) speak. rmw_cyclonedds frames requests
//! and replies differently: a 16-byte header `{uint64 client_guid; int64 sequence}` in front
//! of the CDR body, no related-sample-identity inline QoS. A server of one mapping cannot
//! answer the other, so `ros2 param` timed out under rmw_cyclonedds. Here one reader per
//! service takes the raw bytes, and each request is answered in the framing it came in:
//!
//! - **Cyclone**: the request writer's GUID prefix starts with the Eclipse vendor id
//!   (0x01 0x10; Cyclone DDS always sets it, DDSI-RTPS 2.2 §8.2.4.2). The header is echoed
//!   in front of the reply, which is what rmw_cyclonedds's client matches on.
//! - **Enhanced** (everyone else): no header; the reply carries the related-sample-identity
//!   inline QoS: the request's own when given (rmw_fastrtps puts its reply reader's GUID
//!   there), else the request's writer GUID and sequence number.
//!
//! Before replying, the server waits (at most 1 s) until its reply writer has matched a
//! reader of the client's participant, as rmw_cyclonedds's own servers do, so that a reply
//! to a freshly discovered client is not lost on a volatile topic.
//!
//! What the values, descriptors and permissions are is the node's business
//! ([`ParamHandler`]); this module is only the wire.
use std::sync::Arc;
use std::time::Duration;

use futures::StreamExt;
use ros2_client::ParameterValue;
use rustdds::no_key::{DataWriter, SimpleDataReader};
use rustdds::policy::{Durability, History, Reliability};
use rustdds::{
    DomainParticipant, QosPolicies, QosPolicyBuilder, RepresentationIdentifier, SampleIdentity,
    SequenceNumber, TopicKind, WriteOptionsBuilder, GUID,
};
use serde::{Deserialize, Serialize};
use tokio::sync::watch;

// ---------------------------------------------------------------------------------------
// Wire types (rcl_interfaces, Jazzy), in .msg field order.

/// `rcl_interfaces/msg/ParameterValue`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WireValue {
    pub r#type: u8,
    pub bool_value: bool,
    pub integer_value: i64,
    pub double_value: f64,
    pub string_value: String,
    pub byte_array_value: Vec<u8>,
    pub bool_array_value: Vec<bool>,
    pub integer_array_value: Vec<i64>,
    pub double_array_value: Vec<f64>,
    pub string_array_value: Vec<String>,
}

/// `rcl_interfaces/msg/ParameterType` constants.
pub mod ptype {
    pub const NOT_SET: u8 = 0;
    pub const BOOL: u8 = 1;
    pub const INTEGER: u8 = 2;
    pub const DOUBLE: u8 = 3;
    pub const STRING: u8 = 4;
    pub const BYTE_ARRAY: u8 = 5;
    pub const BOOL_ARRAY: u8 = 6;
    pub const INTEGER_ARRAY: u8 = 7;
    pub const DOUBLE_ARRAY: u8 = 8;
    pub const STRING_ARRAY: u8 = 9;
}

/// The `ParameterType` of a value.
pub fn type_of(v: &ParameterValue) -> u8 {
    use ParameterValue as V;
    match v {
        V::NotSet => ptype::NOT_SET,
        V::Boolean(_) => ptype::BOOL,
        V::Integer(_) => ptype::INTEGER,
        V::Double(_) => ptype::DOUBLE,
        V::String(_) => ptype::STRING,
        V::ByteArray(_) => ptype::BYTE_ARRAY,
        V::BooleanArray(_) => ptype::BOOL_ARRAY,
        V::IntegerArray(_) => ptype::INTEGER_ARRAY,
        V::DoubleArray(_) => ptype::DOUBLE_ARRAY,
        V::StringArray(_) => ptype::STRING_ARRAY,
    }
}

impl From<&ParameterValue> for WireValue {
    fn from(v: &ParameterValue) -> WireValue {
        use ParameterValue as V;
        let mut w = WireValue {
            r#type: type_of(v),
            ..Default::default()
        };
        match v {
            V::NotSet => {}
            V::Boolean(b) => w.bool_value = *b,
            V::Integer(i) => w.integer_value = *i,
            V::Double(d) => w.double_value = *d,
            V::String(s) => w.string_value = s.clone(),
            V::ByteArray(a) => w.byte_array_value = a.clone(),
            V::BooleanArray(a) => w.bool_array_value = a.clone(),
            V::IntegerArray(a) => w.integer_array_value = a.clone(),
            V::DoubleArray(a) => w.double_array_value = a.clone(),
            V::StringArray(a) => w.string_array_value = a.clone(),
        }
        w
    }
}

impl WireValue {
    /// The value; an unknown type code is an error naming it.
    pub fn value(&self) -> Result<ParameterValue, String> {
        use ParameterValue as V;
        Ok(match self.r#type {
            ptype::NOT_SET => V::NotSet,
            ptype::BOOL => V::Boolean(self.bool_value),
            ptype::INTEGER => V::Integer(self.integer_value),
            ptype::DOUBLE => V::Double(self.double_value),
            ptype::STRING => V::String(self.string_value.clone()),
            ptype::BYTE_ARRAY => V::ByteArray(self.byte_array_value.clone()),
            ptype::BOOL_ARRAY => V::BooleanArray(self.bool_array_value.clone()),
            ptype::INTEGER_ARRAY => V::IntegerArray(self.integer_array_value.clone()),
            ptype::DOUBLE_ARRAY => V::DoubleArray(self.double_array_value.clone()),
            ptype::STRING_ARRAY => V::StringArray(self.string_array_value.clone()),
            t => return Err(format!("unknown parameter type {t}")),
        })
    }
}

/// `rcl_interfaces/msg/Parameter`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WireParameter {
    pub name: String,
    pub value: WireValue,
}

/// `rcl_interfaces/msg/FloatingPointRange` (inclusive; step 0 = continuous).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct FloatingPointRange {
    pub from_value: f64,
    pub to_value: f64,
    pub step: f64,
}

/// `rcl_interfaces/msg/IntegerRange` (inclusive; step 0 = any).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct IntegerRange {
    pub from_value: i64,
    pub to_value: i64,
    pub step: u64,
}

/// `rcl_interfaces/msg/ParameterDescriptor`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Descriptor {
    pub name: String,
    pub r#type: u8,
    pub description: String,
    pub additional_constraints: String,
    pub read_only: bool,
    pub dynamic_typing: bool,
    /// At most one entry (`FloatingPointRange[<=1]`).
    pub floating_point_range: Vec<FloatingPointRange>,
    pub integer_range: Vec<IntegerRange>,
}

/// `rcl_interfaces/msg/SetParametersResult`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SetResult {
    pub successful: bool,
    pub reason: String,
}

impl From<Result<(), String>> for SetResult {
    fn from(r: Result<(), String>) -> SetResult {
        match r {
            Ok(()) => SetResult {
                successful: true,
                reason: String::new(),
            },
            Err(reason) => SetResult {
                successful: false,
                reason,
            },
        }
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ListRequest {
    pub prefixes: Vec<String>,
    pub depth: u64,
}
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ListResponse {
    pub names: Vec<String>,
    pub prefixes: Vec<String>,
}
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NamesRequest {
    pub names: Vec<String>,
}
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GetResponse {
    pub values: Vec<WireValue>,
}
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TypesResponse {
    pub types: Vec<u8>,
}
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DescribeResponse {
    pub descriptors: Vec<Descriptor>,
}
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SetRequest {
    pub parameters: Vec<WireParameter>,
}
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SetResponse {
    pub results: Vec<SetResult>,
}
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SetAtomicallyResponse {
    pub result: SetResult,
}

// ---------------------------------------------------------------------------------------
// The node's side.

/// What a node's parameters are and which may change. Implementations are called on the
/// I/O runtime (never on a step thread) and may lock.
pub trait ParamHandler: Send + Sync {
    /// Every declared name, sorted.
    fn names(&self) -> Vec<String>;
    fn get(&self, name: &str) -> Option<ParameterValue>;
    fn describe(&self, name: &str) -> Option<Descriptor>;
    /// Applies all of `changes` or none; the error says why (naming the parameter).
    fn set_all(&self, changes: &[(String, ParameterValue)]) -> Result<(), String>;
}

/// `list_parameters` semantics of rclcpp: names under any of `prefixes` (all when none),
/// at most `depth` levels below the prefix (0 = any), and the prefixes found.
pub fn list(names: &[String], req: &ListRequest) -> ListResponse {
    const SEP: char = '.';
    let mut out = ListResponse::default();
    let depth_ok = |rest: &str| req.depth == 0 || (rest.matches(SEP).count() as u64) < req.depth;
    for n in names {
        let matched = if req.prefixes.is_empty() {
            depth_ok(n)
        } else {
            req.prefixes.iter().any(|p| {
                n == p
                    || (n.starts_with(p.as_str())
                        && n[p.len()..].starts_with(SEP)
                        && depth_ok(&n[p.len() + 1..]))
            })
        };
        if matched {
            out.names.push(n.clone());
            if let Some(i) = n.rfind(SEP) {
                let prefix = n[..i].to_string();
                if !out.prefixes.contains(&prefix) {
                    out.prefixes.push(prefix);
                }
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------------------
// Framing.

/// How a request arrived, so that its reply goes back the same way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Framing {
    /// rmw_cyclonedds: the 16-byte header, echoed.
    Cyclone { header: [u8; 16] },
    /// Enhanced mapping: the reply's related sample identity.
    Enhanced { related: SampleIdentity },
}

/// DDSI vendor id of Eclipse Cyclone DDS.
pub const VENDOR_ECLIPSE: [u8; 2] = [0x01, 0x10];

/// Splits a raw request (CDR body without the encapsulation header) into its framing and
/// body: see the module docs.
pub fn unframe(
    writer: GUID,
    sequence: SequenceNumber,
    related: Option<SampleIdentity>,
    body: &[u8],
) -> Result<(Framing, &[u8]), String> {
    let prefix = writer.prefix.as_ref();
    if prefix[0..2] == VENDOR_ECLIPSE {
        if body.len() < 16 {
            return Err(format!(
                "request of {} bytes from a Cyclone DDS client, shorter than its 16-byte header",
                body.len()
            ));
        }
        let mut header = [0u8; 16];
        header.copy_from_slice(&body[..16]);
        return Ok((Framing::Cyclone { header }, &body[16..]));
    }
    let related = match related {
        Some(mut r) if r.writer_guid != GUID::GUID_UNKNOWN => {
            // rmw_fastrtps leaves the sequence number unknown and names its reply reader.
            if i64::from(r.sequence_number) <= 0 {
                r.sequence_number = sequence;
            }
            r
        }
        _ => SampleIdentity {
            writer_guid: writer,
            sequence_number: sequence,
        },
    };
    Ok((Framing::Enhanced { related }, body))
}

/// The reply body (CDR without the encapsulation header) in the request's framing.
pub fn frame_reply<R: Serialize>(framing: &Framing, reply: &R) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(128);
    if let Framing::Cyclone { header } = framing {
        out.extend_from_slice(header);
    }
    rustdds::serialization::to_writer_with_rep_id(
        &mut out,
        reply,
        RepresentationIdentifier::CDR_LE,
    )
    .map_err(|e| format!("reply serialization: {e}"))?;
    Ok(out)
}

/// Decodes a request body.
pub fn decode<R: serde::de::DeserializeOwned>(
    body: &[u8],
    rep: RepresentationIdentifier,
) -> Result<R, String> {
    rustdds::serialization::deserialize_from_cdr_with_rep_id::<R>(body, rep)
        .map(|(r, _)| r)
        .map_err(|e| format!("undecodable request: {e}"))
}

// ---------------------------------------------------------------------------------------
// Raw DDS endpoints.

/// A sample's CDR body, without its 4-byte encapsulation header, and its representation.
#[derive(Debug, Clone)]
pub struct Raw {
    pub rep: RepresentationIdentifier,
    pub body: Vec<u8>,
}

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct RawError(String);

pub struct RawAdapter;

const RAW_REPS: [RepresentationIdentifier; 2] = [
    RepresentationIdentifier::CDR_LE,
    RepresentationIdentifier::CDR_BE,
];

impl rustdds::no_key::DeserializerAdapter<Raw> for RawAdapter {
    type Error = RawError;
    type Decoded = Raw;
    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &RAW_REPS
    }
    fn transform_decoded(decoded: Raw) -> Raw {
        decoded
    }
}

#[derive(Clone)]
pub struct RawDecoder;

impl<'de> rustdds::no_key::Decode<'de, Raw> for RawDecoder {
    type Error = RawError;
    fn decode_bytes(
        self,
        input: &'de [u8],
        rep: RepresentationIdentifier,
    ) -> Result<Raw, RawError> {
        Ok(Raw {
            rep,
            body: input.to_vec(),
        })
    }
}

impl rustdds::no_key::DefaultDecoder<Raw> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder;
}

impl rustdds::no_key::SerializerAdapter<Raw> for RawAdapter {
    type Error = RawError;
    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }
    fn to_bytes(value: &Raw) -> Result<rustdds::bytes::Bytes, RawError> {
        Ok(rustdds::bytes::Bytes::copy_from_slice(&value.body))
    }
}

/// rmw's default service QoS (`rmw_qos_profile_services_default`): reliable, volatile,
/// keep last 10.
pub fn service_qos() -> QosPolicies {
    QosPolicyBuilder::new()
        .reliability(Reliability::Reliable {
            max_blocking_time: rustdds::Duration::from_millis(100),
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
        .build()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Service {
    List,
    Get,
    Types,
    Describe,
    Set,
    SetAtomically,
}

const SERVICES: [(Service, &str, &str); 6] = [
    (Service::List, "list_parameters", "ListParameters"),
    (Service::Get, "get_parameters", "GetParameters"),
    (Service::Types, "get_parameter_types", "GetParameterTypes"),
    (
        Service::Describe,
        "describe_parameters",
        "DescribeParameters",
    ),
    (Service::Set, "set_parameters", "SetParameters"),
    (
        Service::SetAtomically,
        "set_parameters_atomically",
        "SetParametersAtomically",
    ),
];

struct Endpoint {
    service: Service,
    reply_topic: String,
    reader: SimpleDataReader<Raw, RawAdapter>,
    writer: DataWriter<Raw, RawAdapter>,
}

/// Called after every successful set with the changes (e.g. to publish
/// `/parameter_events` or log them).
pub type OnChange = Box<dyn Fn(&[(String, ParameterValue)]) + Send + Sync>;

/// The six services of node `fq_name` (e.g. `/pilot`), on `dp`.
pub struct ParamServer {
    dp: DomainParticipant,
    endpoints: Vec<Endpoint>,
    handler: Arc<dyn ParamHandler>,
    /// Called after every successful set with the changes (e.g. to publish
    /// `/parameter_events` or log them).
    on_change: OnChange,
}

impl ParamServer {
    /// Topics `rq/<node>/<service>Request` and `rr/<node>/<service>Reply`, types
    /// `rcl_interfaces::srv::dds_::<Service>_Request_` / `_Response_` (both mappings use
    /// the same names; only the payload framing differs).
    pub fn create(
        dp: &DomainParticipant,
        fq_name: &str,
        handler: Arc<dyn ParamHandler>,
        on_change: OnChange,
    ) -> Result<ParamServer, String> {
        let qos = service_qos();
        let err = |what: &str, e: &dyn std::fmt::Debug| format!("DDS: cannot create {what}: {e:?}");
        let publisher = dp
            .create_publisher(&qos)
            .map_err(|e| err("the parameter services' publisher", &e))?;
        let subscriber = dp
            .create_subscriber(&qos)
            .map_err(|e| err("the parameter services' subscriber", &e))?;
        let base = fq_name.trim_start_matches('/');
        let mut endpoints = Vec::new();
        for (service, name, ty) in SERVICES {
            let rq = dp
                .create_topic(
                    format!("rq/{base}/{name}Request"),
                    format!("rcl_interfaces::srv::dds_::{ty}_Request_"),
                    &qos,
                    TopicKind::NoKey,
                )
                .map_err(|e| err(&format!("the {name} request topic"), &e))?;
            let rr = dp
                .create_topic(
                    format!("rr/{base}/{name}Reply"),
                    format!("rcl_interfaces::srv::dds_::{ty}_Response_"),
                    &qos,
                    TopicKind::NoKey,
                )
                .map_err(|e| err(&format!("the {name} reply topic"), &e))?;
            let reader = subscriber
                .create_simple_datareader_no_key::<Raw, RawAdapter>(&rq, Some(qos.clone()))
                .map_err(|e| err(&format!("the {name} request reader"), &e))?;
            let writer = publisher
                .create_datawriter_no_key::<Raw, RawAdapter>(&rr, Some(qos.clone()))
                .map_err(|e| err(&format!("the {name} reply writer"), &e))?;
            endpoints.push(Endpoint {
                service,
                reply_topic: format!("rr/{base}/{name}Reply"),
                reader,
                writer,
            });
        }
        Ok(ParamServer {
            dp: dp.clone(),
            endpoints,
            handler,
            on_change,
        })
    }

    /// Serves until `stop` changes.
    pub async fn run(&self, mut stop: watch::Receiver<bool>) {
        let streams = self
            .endpoints
            .iter()
            .map(|ep| ep.reader.as_async_stream().map(move |r| (ep, r)).boxed());
        let mut all = futures::stream::select_all(streams);
        loop {
            tokio::select! {
                next = all.next() => {
                    let Some((ep, item)) = next else { return };
                    match item {
                        Ok(dcc) => {
                            let related = dcc.related_sample_identity();
                            let (writer, seq) = (dcc.writer_guid(), dcc.sequence_number);
                            let raw = dcc.into_value();
                            if let Err(e) = self.answer(ep, writer, seq, related, &raw).await {
                                log_warn(&format!("parameter service: {e}"));
                            }
                        }
                        Err(e) => log_warn(&format!("parameter service: cannot read a request: {e:?}")),
                    }
                }
                _ = stop.changed() => return,
            }
        }
    }

    async fn answer(
        &self,
        ep: &Endpoint,
        writer: GUID,
        seq: SequenceNumber,
        related: Option<SampleIdentity>,
        raw: &Raw,
    ) -> Result<(), String> {
        let (framing, body) = unframe(writer, seq, related, &raw.body)?;
        let h = &self.handler;
        let reply = match ep.service {
            Service::List => {
                let req: ListRequest = decode(body, raw.rep)?;
                frame_reply(&framing, &list(&h.names(), &req))?
            }
            Service::Get => {
                let req: NamesRequest = decode(body, raw.rep)?;
                let values = req
                    .names
                    .iter()
                    .map(|n| WireValue::from(&h.get(n).unwrap_or(ParameterValue::NotSet)))
                    .collect();
                frame_reply(&framing, &GetResponse { values })?
            }
            Service::Types => {
                let req: NamesRequest = decode(body, raw.rep)?;
                let types = req
                    .names
                    .iter()
                    .map(|n| h.get(n).map_or(ptype::NOT_SET, |v| type_of(&v)))
                    .collect();
                frame_reply(&framing, &TypesResponse { types })?
            }
            Service::Describe => {
                let req: NamesRequest = decode(body, raw.rep)?;
                // rclcpp answers an unknown name with an empty descriptor of that name.
                let descriptors = req
                    .names
                    .iter()
                    .map(|n| {
                        h.describe(n).unwrap_or_else(|| Descriptor {
                            name: n.clone(),
                            ..Default::default()
                        })
                    })
                    .collect();
                frame_reply(&framing, &DescribeResponse { descriptors })?
            }
            Service::Set => {
                let req: SetRequest = decode(body, raw.rep)?;
                let mut results = Vec::new();
                for p in &req.parameters {
                    let r = p.value.value().and_then(|v| {
                        let change = [(p.name.clone(), v)];
                        h.set_all(&change).map(|()| (self.on_change)(&change))
                    });
                    results.push(SetResult::from(r));
                }
                frame_reply(&framing, &SetResponse { results })?
            }
            Service::SetAtomically => {
                let req: SetRequest = decode(body, raw.rep)?;
                let changes: Result<Vec<(String, ParameterValue)>, String> = req
                    .parameters
                    .iter()
                    .map(|p| p.value.value().map(|v| (p.name.clone(), v)))
                    .collect();
                let r = changes.and_then(|c| h.set_all(&c).map(|()| (self.on_change)(&c)));
                frame_reply(&framing, &SetAtomicallyResponse { result: r.into() })?
            }
        };
        self.wait_for_client(ep, writer).await;
        let mut opts = WriteOptionsBuilder::new().source_timestamp(rustdds::Timestamp::now());
        if let Framing::Enhanced { related } = framing {
            opts = opts.related_sample_identity(related);
        }
        ep.writer
            .async_write_with_options(
                Raw {
                    rep: RepresentationIdentifier::CDR_LE,
                    body: reply,
                },
                opts.build(),
            )
            .await
            .map(|_| ())
            .map_err(|e| format!("cannot send the reply: {e:?}"))
    }

    /// Waits until discovery knows a reply reader of the client's participant (RustDDS
    /// matches a compatible reader as soon as it is discovered; its writer's own
    /// matched-subscription list is a placeholder in 0.15.1).
    async fn wait_for_client(&self, ep: &Endpoint, client_writer: GUID) {
        for _ in 0..200 {
            if self.dp.discovered_readers().iter().any(|r| {
                let d = &r.subscription_topic_data;
                d.key().prefix == client_writer.prefix && *d.topic_name() == ep.reply_topic
            }) {
                return;
            }
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
    }
}

fn log_warn(msg: &str) {
    log::warn!(target: "biopilot::params", "{msg}");
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guid(prefix0: [u8; 2]) -> GUID {
        let mut b = [7u8; 16];
        b[0..2].copy_from_slice(&prefix0);
        b[12..16].copy_from_slice(&[0, 0, 1, 3]);
        GUID::from_bytes(b)
    }

    #[test]
    fn list_follows_rclcpp_prefix_and_depth_rules() {
        let names: Vec<String> = [
            "mode",
            "limits.collective",
            "limits.cyclic_lateral",
            "pao.dither.collective",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let all = list(&names, &ListRequest::default());
        assert_eq!(all.names, names);
        assert_eq!(all.prefixes, vec!["limits", "pao.dither"]);
        let lim = list(
            &names,
            &ListRequest {
                prefixes: vec!["limits".into()],
                depth: 0,
            },
        );
        assert_eq!(
            lim.names,
            vec!["limits.collective", "limits.cyclic_lateral"]
        );
        let top = list(
            &names,
            &ListRequest {
                prefixes: vec![],
                depth: 1,
            },
        );
        assert_eq!(top.names, vec!["mode"]);
        let pao = list(
            &names,
            &ListRequest {
                prefixes: vec!["pao".into()],
                depth: 1,
            },
        );
        assert!(pao.names.is_empty(), "{pao:?}");
    }

    #[test]
    fn cyclone_requests_are_unframed_and_the_header_echoed() {
        let mut body = vec![0xAAu8; 8];
        body.extend_from_slice(&5i64.to_le_bytes());
        let req = ListRequest {
            prefixes: vec!["limits".into()],
            depth: 3,
        };
        rustdds::serialization::to_writer_with_rep_id(
            &mut body,
            &req,
            RepresentationIdentifier::CDR_LE,
        )
        .unwrap();
        let w = guid(VENDOR_ECLIPSE);
        let (f, rest) = unframe(w, SequenceNumber::from(1i64), None, &body).unwrap();
        let Framing::Cyclone { header } = f else {
            panic!("{f:?}")
        };
        assert_eq!(&header[..], &body[..16]);
        let back: ListRequest = decode(rest, RepresentationIdentifier::CDR_LE).unwrap();
        assert_eq!(back, req);
        let reply = frame_reply(&f, &ListResponse::default()).unwrap();
        assert_eq!(&reply[..16], &body[..16]);
        // Too short for the header: a named error, no panic.
        assert!(unframe(w, SequenceNumber::from(1i64), None, &body[..10])
            .unwrap_err()
            .contains("16-byte header"));
    }

    #[test]
    fn enhanced_replies_name_the_request_or_its_related_identity() {
        let w = guid([0x01, 0x0f]);
        let (f, rest) = unframe(w, SequenceNumber::from(9i64), None, b"abcd").unwrap();
        assert_eq!(rest, b"abcd");
        assert_eq!(
            f,
            Framing::Enhanced {
                related: SampleIdentity {
                    writer_guid: w,
                    sequence_number: SequenceNumber::from(9i64)
                }
            }
        );
        // rmw_fastrtps: its reply reader's GUID, unknown sequence number.
        let reader = guid([0x01, 0x0f]);
        let given = SampleIdentity {
            writer_guid: reader,
            sequence_number: SequenceNumber::UNKNOWN,
        };
        let (f, _) = unframe(w, SequenceNumber::from(9i64), Some(given), b"").unwrap();
        assert_eq!(
            f,
            Framing::Enhanced {
                related: SampleIdentity {
                    writer_guid: reader,
                    sequence_number: SequenceNumber::from(9i64)
                }
            }
        );
        let reply = frame_reply(&f, &SetAtomicallyResponse::default()).unwrap();
        let back: SetAtomicallyResponse = decode(&reply, RepresentationIdentifier::CDR_LE).unwrap();
        assert_eq!(back, SetAtomicallyResponse::default());
    }

    #[test]
    fn values_round_trip_through_the_wire_type() {
        use ParameterValue as V;
        for v in [
            V::NotSet,
            V::Boolean(true),
            V::Integer(-3),
            V::Double(0.25),
            V::String("x".into()),
            V::DoubleArray(vec![1.0, 2.0]),
            V::StringArray(vec!["a".into()]),
        ] {
            let w = WireValue::from(&v);
            assert_eq!(format!("{:?}", w.value().unwrap()), format!("{v:?}"));
        }
        let bad = WireValue {
            r#type: 42,
            ..Default::default()
        };
        assert!(bad.value().unwrap_err().contains("42"));
    }
}
