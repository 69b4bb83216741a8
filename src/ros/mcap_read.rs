//! Reading recorded topics back out of an MCAP file (`biopilot replay`, tests): the
//! messages of one topic in file order, decoded into a wire type, with the topic's schema
//! name checked against the type's.
use serde::de::DeserializeOwned;

use super::media::from_cdr_bytes;
use super::messages::RosType;

/// One recorded message.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorded<M> {
    pub log_time_ns: u64,
    pub msg: M,
}

/// The topics of a file and their schema names.
pub fn topics(data: &[u8]) -> Result<Vec<(String, String)>, String> {
    let summary = mcap::Summary::read(data)
        .map_err(|e| format!("not a readable MCAP file: {e}"))?
        .ok_or("the MCAP file has no summary (was the recording closed?)")?;
    let mut out: Vec<(String, String)> = summary
        .channels
        .values()
        .map(|c| {
            (
                c.topic.clone(),
                c.schema.as_ref().map_or(String::new(), |s| s.name.clone()),
            )
        })
        .collect();
    out.sort();
    Ok(out)
}

/// Every message on `topic`, decoded as `M`, in file order. A message of another schema on
/// that topic, or one that does not decode, is an error naming the topic and its index.
pub fn read_topic<M: RosType + DeserializeOwned>(
    data: &[u8],
    topic: &str,
) -> Result<Vec<Recorded<M>>, String> {
    let want = M::ros_type_name();
    let mut out = Vec::new();
    let stream =
        mcap::MessageStream::new(data).map_err(|e| format!("not a readable MCAP file: {e}"))?;
    for m in stream {
        let m = m.map_err(|e| format!("MCAP file damaged: {e}"))?;
        if m.channel.topic != topic {
            continue;
        }
        let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        if schema != want {
            return Err(format!("topic {topic} carries {schema}, expected {want}"));
        }
        let msg = from_cdr_bytes::<M>(&m.data)
            .map_err(|e| format!("topic {topic}, message {}: {e}", out.len()))?;
        out.push(Recorded {
            log_time_ns: m.log_time,
            msg,
        });
    }
    Ok(out)
}
