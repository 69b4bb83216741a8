//! Recording and live view of a node's topics (issue 19): one handle the DDS I/O tasks log
//! messages to, one worker thread (`<node>-media`) that writes them into an MCAP file
//! (`mcap_record`) and hands them to the Foxglove WebSocket server (`live_view`).
//!
//! Real time: nothing here runs on a step thread. The I/O task that received or published
//! a message serializes it once (CDR, as on the wire) and `try_send`s it into a bounded
//! channel; when the worker falls behind, messages are dropped and counted
//! (`media_dropped` in /diagnostics), never waited for. File writes, compression and the
//! WebSocket fan-out happen on the worker.
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};

use serde::Serialize;

use super::live_view::LiveView;
use super::mcap_record::{qos_metadata, McapRecorder};
pub use super::media_item::ChannelInfo;
use super::media_item::Item;
use super::messages::RosType;
use super::ros_schemas;

/// Messages buffered between the I/O tasks and the worker: about 5 s of a 1 kHz node's
/// traffic (input, output and the slower topics).
const QUEUE: usize = 16_384;

/// What the node asked for (parameters `record`, `foxglove.port`, `foxglove.host`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MediaConfig {
    /// MCAP file to record into; empty = no recording.
    pub record: String,
    /// Foxglove WebSocket port; 0 = no live view.
    pub foxglove_port: u16,
    pub foxglove_host: String,
    /// Node name for the file's metadata and the server's name, e.g. `/biopilot/pilot`.
    pub node: String,
}

impl MediaConfig {
    pub fn enabled(&self) -> bool {
        !self.record.is_empty() || self.foxglove_port != 0
    }
}

/// A channel (topic) registered with [`Media::channel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chan(u16);

impl Chan {
    /// The channel of a disabled [`Media`]: logging to it does nothing.
    pub const OFF: Chan = Chan(u16::MAX);
}

struct Shared {
    tx: Mutex<Option<SyncSender<Item>>>,
    next_chan: Mutex<u16>,
    logged: AtomicU64,
    dropped: AtomicU64,
    worker: Mutex<Option<std::thread::JoinHandle<Result<String, String>>>>,
}

/// Counters of a running [`Media`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MediaCounts {
    pub logged: u64,
    pub dropped: u64,
}

/// The handle: cheap to clone, a no-op when disabled.
#[derive(Clone, Default)]
pub struct Media {
    shared: Option<Arc<Shared>>,
    /// The local port the live view listens on (0 when off; useful with port 0 → any).
    pub foxglove_port: u16,
}

impl std::fmt::Debug for Media {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Media")
            .field("enabled", &self.shared.is_some())
            .field("foxglove_port", &self.foxglove_port)
            .finish()
    }
}

/// CDR little endian with its 4-byte encapsulation header: the bytes DDS sends and
/// rosbag2 stores.
pub fn cdr_bytes<M: Serialize>(msg: &M) -> Result<Vec<u8>, String> {
    let mut buf = Vec::with_capacity(128);
    buf.extend_from_slice(&[0, 1, 0, 0]);
    rustdds::serialization::to_writer_with_rep_id(
        &mut buf,
        msg,
        rustdds::RepresentationIdentifier::CDR_LE,
    )
    .map_err(|e| format!("CDR serialization: {e}"))?;
    Ok(buf)
}

/// Decodes [`cdr_bytes`] (either byte order, as its header says).
pub fn from_cdr_bytes<M: serde::de::DeserializeOwned>(data: &[u8]) -> Result<M, String> {
    if data.len() < 4 {
        return Err(format!(
            "CDR message of {} bytes, shorter than its header",
            data.len()
        ));
    }
    let rep = rustdds::RepresentationIdentifier::from_bytes(&data[0..2])
        .map_err(|e| format!("CDR header: {e:?}"))?;
    rustdds::serialization::deserialize_from_cdr_with_rep_id::<M>(&data[4..], rep)
        .map(|(m, _)| m)
        .map_err(|e| format!("CDR decoding: {e}"))
}

impl Media {
    /// A disabled handle.
    pub fn off() -> Media {
        Media::default()
    }

    /// Opens the recording and/or starts the live view; a bad file or a busy port is an
    /// error naming the parameter.
    pub fn start(cfg: &MediaConfig) -> Result<Media, String> {
        if !cfg.enabled() {
            return Ok(Media::off());
        }
        let recorder = if cfg.record.is_empty() {
            None
        } else {
            Some(
                McapRecorder::create(&cfg.record, &cfg.node)
                    .map_err(|e| format!("parameter record: {e}"))?,
            )
        };
        let (live, port) = if cfg.foxglove_port == 0 {
            (None, 0)
        } else {
            let l = LiveView::start(&cfg.foxglove_host, cfg.foxglove_port, &cfg.node)
                .map_err(|e| format!("parameter foxglove.port: {e}"))?;
            let p = l.port();
            (Some(l), p)
        };
        let (tx, rx) = sync_channel(QUEUE);
        let name = cfg
            .node
            .rsplit('/')
            .next()
            .filter(|s| !s.is_empty())
            .unwrap_or("node");
        let worker = std::thread::Builder::new()
            .name(format!("{name}-media"))
            .spawn(move || run_worker(rx, recorder, live))
            .map_err(|e| format!("cannot start the media thread: {e}"))?;
        Ok(Media {
            shared: Some(Arc::new(Shared {
                tx: Mutex::new(Some(tx)),
                next_chan: Mutex::new(0),
                logged: AtomicU64::new(0),
                dropped: AtomicU64::new(0),
                worker: Mutex::new(Some(worker)),
            })),
            foxglove_port: port,
        })
    }

    pub fn enabled(&self) -> bool {
        self.shared.is_some()
    }

    /// Registers `topic` carrying `M` (`qos` = the profile this node offers or requests,
    /// written as rosbag2's `offered_qos_profiles`). Called at start-up.
    pub fn channel<M: RosType>(
        &self,
        topic: &str,
        qos: Option<&ros2_client::QosProfile>,
    ) -> Result<Chan, String> {
        let Some(sh) = &self.shared else {
            return Ok(Chan::OFF);
        };
        let info = ChannelInfo {
            topic: topic.to_string(),
            type_name: M::ros_type_name(),
            schema: ros_schemas::ros2msg::<M>()?,
            metadata: qos.map(qos_metadata).unwrap_or_default(),
        };
        let id = {
            let mut n = sh.next_chan.lock().map_err(|_| "media: poisoned lock")?;
            let id = *n;
            *n += 1;
            id
        };
        let tx = sh.tx.lock().map_err(|_| "media: poisoned lock")?;
        if let Some(tx) = tx.as_ref() {
            tx.send(Item::Channel(id, Box::new(info)))
                .map_err(|_| "media: the media thread stopped".to_string())?;
        }
        Ok(Chan(id))
    }

    /// Logs one message (`log_time_ns`: when this node received or published it, ns since
    /// the epoch; `publish_time_ns`: when it was sent, the same for our own messages).
    /// Never blocks: a full queue drops the message and counts it.
    pub fn log<M: Serialize>(&self, chan: Chan, log_time_ns: u64, publish_time_ns: u64, msg: &M) {
        let Some(sh) = &self.shared else { return };
        if chan == Chan::OFF {
            return;
        }
        let Ok(data) = cdr_bytes(msg) else {
            sh.dropped.fetch_add(1, Relaxed);
            return;
        };
        let item = Item::Message {
            chan: chan.0,
            log_time_ns,
            publish_time_ns,
            data,
        };
        let sent = match sh.tx.lock() {
            Ok(tx) => match tx.as_ref().map(|t| t.try_send(item)) {
                Some(Ok(())) => true,
                Some(Err(TrySendError::Full(_) | TrySendError::Disconnected(_))) | None => false,
            },
            Err(_) => false,
        };
        if sent {
            sh.logged.fetch_add(1, Relaxed);
        } else {
            sh.dropped.fetch_add(1, Relaxed);
        }
    }

    /// [`Self::log`] for offline writers (`biopilot sim --mcap`): waits for room in the
    /// queue instead of dropping. Never call it from a real-time path.
    pub fn log_wait<M: Serialize>(&self, chan: Chan, time_ns: u64, msg: &M) -> Result<(), String> {
        let Some(sh) = &self.shared else {
            return Ok(());
        };
        let data = cdr_bytes(msg)?;
        let tx = sh
            .tx
            .lock()
            .map_err(|_| "media: poisoned lock".to_string())?
            .clone()
            .ok_or("media: already finished")?;
        tx.send(Item::Message {
            chan: chan.0,
            log_time_ns: time_ns,
            publish_time_ns: time_ns,
            data,
        })
        .map_err(|_| "media: the media thread stopped".to_string())?;
        sh.logged.fetch_add(1, Relaxed);
        Ok(())
    }

    /// [`Self::log`] stamped now (CLOCK_REALTIME) for both times.
    pub fn log_now<M: Serialize>(&self, chan: Chan, msg: &M) {
        if self.shared.is_some() {
            let now = crate::runtime::timing::realtime_ns().max(0) as u64;
            self.log(chan, now, now, msg);
        }
    }

    pub fn counts(&self) -> MediaCounts {
        self.shared
            .as_ref()
            .map(|s| MediaCounts {
                logged: s.logged.load(Relaxed),
                dropped: s.dropped.load(Relaxed),
            })
            .unwrap_or_default()
    }

    /// Closes the queue, lets the worker write what is queued and finish the file
    /// (summary, index, rosbag2 metadata); returns its summary line. Idempotent.
    pub fn finish(&self) -> Option<Result<String, String>> {
        let sh = self.shared.as_ref()?;
        if let Ok(mut tx) = sh.tx.lock() {
            tx.take();
        }
        let handle = sh.worker.lock().ok()?.take()?;
        Some(
            handle
                .join()
                .unwrap_or_else(|_| Err("the media thread panicked".into())),
        )
    }
}

fn run_worker(
    rx: Receiver<Item>,
    mut recorder: Option<McapRecorder>,
    live: Option<LiveView>,
) -> Result<String, String> {
    let mut live = live;
    let mut first_error: Option<String> = None;
    while let Ok(item) = rx.recv() {
        if let Some(r) = recorder.as_mut() {
            if let Err(e) = r.handle(&item) {
                // Keep the live view going; report the recording's first error at the end.
                note!("media: recording stopped: {e}");
                first_error.get_or_insert(e);
                recorder = None;
            }
        }
        if let Some(l) = live.as_mut() {
            l.handle(&item);
        }
    }
    let mut summary = Vec::new();
    if let Some(r) = recorder {
        summary.push(r.finish()?);
    }
    if let Some(l) = live {
        summary.push(l.stop());
    }
    match first_error {
        Some(e) => Err(e),
        None => Ok(summary.join("; ")),
    }
}

/// The media parameters every node declares (listed in its `SPECS`).
pub const RECORD_SPEC: crate::ros::params::ParamSpec = crate::ros::params::ParamSpec {
    name: "record",
    default: || ros2_client::ParameterValue::String(String::new()),
    description:
        "MCAP file to record the node's topics into (rosbag2 layout); empty = no recording",
};
pub const FOXGLOVE_PORT_SPEC: crate::ros::params::ParamSpec = crate::ros::params::ParamSpec {
    name: "foxglove.port",
    default: || ros2_client::ParameterValue::Integer(0),
    description: "Foxglove WebSocket live view on this TCP port; 0 = off",
};
pub const FOXGLOVE_HOST_SPEC: crate::ros::params::ParamSpec = crate::ros::params::ParamSpec {
    name: "foxglove.host",
    default: || ros2_client::ParameterValue::String("127.0.0.1".into()),
    description: "address the Foxglove live view binds to (0.0.0.0 = every interface)",
};

/// The validated media parameters (`node` is the fully qualified node name).
pub fn config_from(
    v: &std::collections::BTreeMap<String, ros2_client::ParameterValue>,
    node: &str,
) -> Result<MediaConfig, crate::ros::params::ParamError> {
    use crate::ros::params::{integer, perr, string};
    let port = integer(v, "foxglove.port")?;
    if !(0..=65_535).contains(&port) {
        return Err(perr(
            "foxglove.port",
            format!("must be 0..=65535, got {port}"),
        ));
    }
    let host = string(v, "foxglove.host")?;
    if host.trim().is_empty() {
        return Err(perr("foxglove.host", "must not be empty"));
    }
    Ok(MediaConfig {
        record: string(v, "record")?,
        foxglove_port: port as u16,
        foxglove_host: host,
        node: node.to_string(),
    })
}

/// The declared values of the media parameters.
pub fn declared(c: &MediaConfig) -> Vec<(&'static str, ros2_client::ParameterValue)> {
    use ros2_client::ParameterValue as V;
    vec![
        ("record", V::String(c.record.clone())),
        ("foxglove.port", V::Integer(c.foxglove_port as i64)),
        ("foxglove.host", V::String(c.foxglove_host.clone())),
    ]
}

/// One topic of a [`Media`]: what an I/O task holds to log the messages it publishes or
/// receives on that topic. Cheap to clone; a no-op when the media are off.
#[derive(Debug, Clone)]
pub struct Tap {
    media: Media,
    chan: Chan,
}

impl Default for Tap {
    fn default() -> Self {
        Tap::off()
    }
}

impl Tap {
    pub fn off() -> Tap {
        Tap {
            media: Media::off(),
            chan: Chan::OFF,
        }
    }

    /// Registers `topic` carrying `M` with `media`.
    pub fn new<M: RosType>(
        media: &Media,
        topic: &str,
        qos: &ros2_client::QosProfile,
    ) -> Result<Tap, String> {
        Ok(Tap {
            media: media.clone(),
            chan: media.channel::<M>(topic, Some(qos))?,
        })
    }

    /// Logs `msg` stamped now.
    pub fn log<M: Serialize>(&self, msg: &M) {
        self.media.log_now(self.chan, msg);
    }

    /// Logs `msg` at `time_ns`, waiting for room (offline writers only).
    pub fn log_wait<M: Serialize>(&self, time_ns: u64, msg: &M) -> Result<(), String> {
        self.media.log_wait(self.chan, time_ns, msg)
    }

    pub fn media(&self) -> &Media {
        &self.media
    }
}

/// The `/diagnostics` keys of a running [`Media`] (none when off), appended to the node's
/// status so that a recording that drops messages is seen.
pub fn diagnostic_values(media: &Media) -> Vec<super::messages::KeyValue> {
    if !media.enabled() {
        return Vec::new();
    }
    let c = media.counts();
    vec![
        super::messages::KeyValue {
            key: "media_messages".into(),
            value: c.logged.to_string(),
        },
        super::messages::KeyValue {
            key: "media_dropped".into(),
            value: c.dropped.to_string(),
        },
    ]
}
