//! The MCAP side of `media`: rosbag2's layout (profile `ros2`, `ros2msg` schemas named
//! `pkg/msg/Type`, `cdr` channels with `offered_qos_profiles` metadata, a `rosbag2`
//! metadata record), zstd chunks, written with the `mcap` crate. Runs on the media thread.
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;

use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions, Writer};
use ros2_client::qos::{Durability, History, Liveliness, Reliability};
use ros2_client::QosProfile;

use super::media_item::{ChannelInfo, Item};

/// Chunks of at most this many bytes (uncompressed): a killed node loses at most about
/// one chunk, a few hundred ms of a 1 kHz node's traffic.
const CHUNK_BYTES: u64 = 256 * 1024;

struct Chan {
    mcap_id: u16,
    topic: String,
    type_name: String,
    metadata: BTreeMap<String, String>,
    sequence: u32,
    count: u64,
}

pub struct McapRecorder {
    path: String,
    node: String,
    writer: Writer<BufWriter<File>>,
    chans: BTreeMap<u16, Chan>,
    first_ns: Option<u64>,
    last_ns: u64,
}

impl McapRecorder {
    /// Creates (truncates) `path`.
    pub fn create(path: &str, node: &str) -> Result<McapRecorder, String> {
        let file = File::create(path).map_err(|e| format!("cannot create {path}: {e}"))?;
        let writer = WriteOptions::new()
            .profile("ros2")
            .library(format!("biopilot {} (mcap-rs)", env!("CARGO_PKG_VERSION")))
            .compression(Some(Compression::Zstd))
            .chunk_size(Some(CHUNK_BYTES))
            .create(BufWriter::new(file))
            .map_err(|e| format!("{path}: {e}"))?;
        Ok(McapRecorder {
            path: path.to_string(),
            node: node.to_string(),
            writer,
            chans: BTreeMap::new(),
            first_ns: None,
            last_ns: 0,
        })
    }

    pub(super) fn handle(&mut self, item: &Item) -> Result<(), String> {
        match item {
            Item::Channel(id, info) => self.add_channel(*id, info),
            Item::Message {
                chan,
                log_time_ns,
                publish_time_ns,
                data,
            } => {
                let Some(c) = self.chans.get_mut(chan) else {
                    return Err(format!("message on unknown channel {chan}"));
                };
                c.sequence = c.sequence.wrapping_add(1);
                c.count += 1;
                self.first_ns = Some(self.first_ns.map_or(*log_time_ns, |f| f.min(*log_time_ns)));
                self.last_ns = self.last_ns.max(*log_time_ns);
                self.writer
                    .write_to_known_channel(
                        &MessageHeader {
                            channel_id: c.mcap_id,
                            sequence: c.sequence,
                            log_time: *log_time_ns,
                            publish_time: *publish_time_ns,
                        },
                        data,
                    )
                    .map_err(|e| format!("{}: {e}", self.path))
            }
        }
    }

    fn add_channel(&mut self, id: u16, info: &ChannelInfo) -> Result<(), String> {
        let schema = self
            .writer
            .add_schema(&info.type_name, "ros2msg", info.schema.as_bytes())
            .map_err(|e| format!("{}: {e}", self.path))?;
        let mcap_id = self
            .writer
            .add_channel(schema, &info.topic, "cdr", &info.metadata)
            .map_err(|e| format!("{}: {e}", self.path))?;
        self.chans.insert(
            id,
            Chan {
                mcap_id,
                topic: info.topic.clone(),
                type_name: info.type_name.clone(),
                metadata: info.metadata.clone(),
                sequence: 0,
                count: 0,
            },
        );
        Ok(())
    }

    /// rosbag2's bag metadata (what `ros2 bag info` prints), stored as rosbag2's MCAP
    /// storage does: a metadata record `rosbag2` with key `serialized_metadata`.
    fn bag_metadata_yaml(&self) -> String {
        let start = self.first_ns.unwrap_or(0);
        let duration = self.last_ns.saturating_sub(start);
        let total: u64 = self.chans.values().map(|c| c.count).sum();
        let file = std::path::Path::new(&self.path)
            .file_name()
            .map(|f| f.to_string_lossy().to_string())
            .unwrap_or_default();
        let mut y = String::new();
        y.push_str("rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n");
        y.push_str(&format!("  duration:\n    nanoseconds: {duration}\n"));
        y.push_str(&format!(
            "  starting_time:\n    nanoseconds_since_epoch: {start}\n"
        ));
        y.push_str(&format!(
            "  message_count: {total}\n  topics_with_message_count:\n"
        ));
        for c in self.chans.values() {
            y.push_str(&format!(
                "    - topic_metadata:\n        name: {}\n        type: {}\n        serialization_format: cdr\n        offered_qos_profiles: {}\n        type_description_hash: \"\"\n      message_count: {}\n",
                c.topic,
                c.type_name,
                yaml_quote(c.metadata.get("offered_qos_profiles").map_or("", String::as_str)),
                c.count
            ));
        }
        y.push_str("  compression_format: \"\"\n  compression_mode: \"\"\n");
        y.push_str(&format!(
            "  relative_file_paths:\n    - {}\n",
            yaml_quote(&file)
        ));
        y.push_str(&format!(
            "  files:\n    - path: {}\n      starting_time:\n        nanoseconds_since_epoch: {start}\n      duration:\n        nanoseconds: {duration}\n      message_count: {total}\n",
            yaml_quote(&file)
        ));
        y.push_str(&format!(
            "  custom_data:\n    recorded_by: {}\n  ros_distro: jazzy\n",
            yaml_quote(&self.node)
        ));
        y
    }

    /// Writes the metadata record, the summary and the footer; returns a summary line.
    pub fn finish(mut self) -> Result<String, String> {
        let meta = Metadata {
            name: "rosbag2".into(),
            metadata: BTreeMap::from([(
                "serialized_metadata".to_string(),
                self.bag_metadata_yaml(),
            )]),
        };
        self.writer
            .write_metadata(&meta)
            .and_then(|_| self.writer.finish().map(|_| ()))
            .map_err(|e| format!("{}: {e}", self.path))?;
        let total: u64 = self.chans.values().map(|c| c.count).sum();
        Ok(format!(
            "recorded {total} messages on {} topics to {}",
            self.chans.len(),
            self.path
        ))
    }
}

/// A YAML double-quoted scalar.
fn yaml_quote(s: &str) -> String {
    let mut o = String::from("\"");
    for ch in s.chars() {
        match ch {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

fn duration_yaml(indent: &str, key: &str, d: Option<std::time::Duration>) -> String {
    // rmw's "infinite" (RMW_DURATION_INFINITE) is i64::MAX ns.
    let (sec, nsec) = match d {
        Some(d) => (d.as_secs(), d.subsec_nanos() as u64),
        None => (9_223_372_036, 854_775_807),
    };
    format!("{indent}{key}:\n{indent}  sec: {sec}\n{indent}  nsec: {nsec}\n")
}

/// rosbag2's channel metadata for a topic offered or requested with `q`:
/// `offered_qos_profiles`, one profile in rosbag2's (Jazzy) YAML form.
pub fn qos_metadata(q: &QosProfile) -> BTreeMap<String, String> {
    let (history, depth) = match q.history {
        History::KeepLast { depth } => ("keep_last", depth),
        History::KeepAll => ("keep_all", 0),
    };
    let reliability = match q.reliability {
        Reliability::BestEffort => "best_effort",
        Reliability::Reliable { .. } => "reliable",
    };
    let durability = match q.durability {
        Durability::Volatile => "volatile",
        Durability::TransientLocal => "transient_local",
    };
    let liveliness = match q.liveliness {
        Liveliness::Automatic => "automatic",
        Liveliness::ManualByTopic => "manual_by_topic",
    };
    let mut y = format!(
        "- history: {history}\n  depth: {depth}\n  reliability: {reliability}\n  durability: {durability}\n"
    );
    y.push_str(&duration_yaml("  ", "deadline", q.deadline));
    y.push_str(&duration_yaml("  ", "lifespan", q.lifespan));
    y.push_str(&format!("  liveliness: {liveliness}\n"));
    y.push_str(&duration_yaml(
        "  ",
        "liveliness_lease_duration",
        q.liveliness_lease,
    ));
    y.push_str("  avoid_ros_namespace_conventions: false\n");
    BTreeMap::from([("offered_qos_profiles".to_string(), y)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::params::Reliability as R;

    #[test]
    fn qos_metadata_is_rosbag2_yaml() {
        let m = qos_metadata(&crate::ros::qos::profile(R::Reliable, 100));
        let y = &m["offered_qos_profiles"];
        assert!(
            y.starts_with("- history: keep_last\n  depth: 100\n  reliability: reliable\n"),
            "{y}"
        );
        assert!(
            y.contains("  deadline:\n    sec: 9223372036\n    nsec: 854775807\n"),
            "{y}"
        );
        let m = qos_metadata(&crate::ros::qos::profile(R::BestEffort, 10));
        assert!(m["offered_qos_profiles"].contains("reliability: best_effort"));
    }

    #[test]
    fn yaml_quote_escapes() {
        assert_eq!(yaml_quote("a\"b\\c"), "\"a\\\"b\\\\c\"");
    }
}
