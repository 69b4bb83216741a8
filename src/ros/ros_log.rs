//! ROS logging for both nodes (issue 19): a `log` logger that honours
//! `--ros-args --log-level LEVEL` (and `--log-level NAME:=LEVEL` per logger, as rcl), writes
//! rcl's console format to stderr and publishes every record it lets through to `/rosout`
//! (`rcl_interfaces/msg/Log`). RustDDS, ros2-client and foxglove log through the `log` and
//! `tracing` crates; their records arrive here too, under the logger names `rustdds`,
//! `ros2_client`, `foxglove` (default level WARN, rate-limited to 20 lines/s each so that a
//! misbehaving peer cannot flood the console).
//!
//! The node's console report (`note!`: the start-up description, the summary at shutdown,
//! start-up errors) stays on stderr whatever the level, and is forwarded to `/rosout` at INFO.
//!
//! Threads: a record can come from any thread (RustDDS logs from its event-loop thread), and
//! publishing from there could deadlock DDS, so the logger only formats, prints and
//! `try_send`s into a bounded queue; the node's I/O runtime drains it into the publisher
//! ([`rosout_task`]). The step threads never log.
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::{Mutex, OnceLock};

use serde::{Deserialize, Serialize};

use super::messages::{RosType, Time};

/// `rcl_interfaces/msg/Log`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RosLog {
    pub stamp: Time,
    pub level: u8,
    pub name: String,
    pub msg: String,
    pub file: String,
    pub function: String,
    pub line: u32,
}

impl RosType for RosLog {
    const PACKAGE: &'static str = "rcl_interfaces";
    const NAME: &'static str = "Log";
}

/// rcl severities (`rcl_interfaces/msg/Log` constants).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Debug = 10,
    Info = 20,
    Warn = 30,
    Error = 40,
    Fatal = 50,
}

impl Severity {
    pub fn parse(s: &str) -> Option<Severity> {
        Some(match s.to_ascii_lowercase().as_str() {
            "debug" => Severity::Debug,
            "info" => Severity::Info,
            "warn" | "warning" => Severity::Warn,
            "error" => Severity::Error,
            "fatal" => Severity::Fatal,
            _ => return None,
        })
    }
    pub fn label(self) -> &'static str {
        match self {
            Severity::Debug => "DEBUG",
            Severity::Info => "INFO",
            Severity::Warn => "WARN",
            Severity::Error => "ERROR",
            Severity::Fatal => "FATAL",
        }
    }
    fn from_log(l: log::Level) -> Severity {
        match l {
            log::Level::Error => Severity::Error,
            log::Level::Warn => Severity::Warn,
            log::Level::Info => Severity::Info,
            log::Level::Debug | log::Level::Trace => Severity::Debug,
        }
    }
}

/// Logger names of the crates whose records are third-party (default WARN).
pub const THIRD_PARTY: &[&str] = &[
    "rustdds",
    "ros2_client",
    "foxglove",
    "mcap",
    "tungstenite",
    "tokio_tungstenite",
];

/// The levels asked for on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLevels {
    /// `--log-level LEVEL`: the node's logger (default INFO).
    pub default: Severity,
    /// `--log-level NAME:=LEVEL`, NAME as rcl names loggers (`biopilot.pilot`, `rustdds`).
    pub named: BTreeMap<String, Severity>,
}

impl Default for LogLevels {
    fn default() -> Self {
        LogLevels {
            default: Severity::Info,
            named: BTreeMap::new(),
        }
    }
}

impl LogLevels {
    /// The threshold of logger `name`: its own level, else its parents' (`a.b` → `a`), else
    /// the default (node loggers) or WARN (third-party crates).
    pub fn threshold(&self, name: &str) -> Severity {
        let mut n = name;
        loop {
            if let Some(l) = self.named.get(n) {
                return *l;
            }
            match n.rfind('.') {
                Some(i) => n = &n[..i],
                None => break,
            }
        }
        if THIRD_PARTY.contains(&root(name)) {
            self.default.max(Severity::Warn)
        } else {
            self.default
        }
    }
}

fn root(name: &str) -> &str {
    name.split(['.', ':']).next().unwrap_or(name)
}

/// `--log-level` values after `--ros-args` (rcl's syntax: `--log-level LEVEL`,
/// `--log-level NAME:=LEVEL`, repeatable). A bad level is an error naming it.
pub fn parse_levels(argv: &[String]) -> Result<LogLevels, String> {
    let mut out = LogLevels::default();
    let mut in_ros = false;
    let mut it = argv.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--ros-args" => in_ros = true,
            "--" => in_ros = false,
            "--log-level" if in_ros => {
                let v = it
                    .next()
                    .ok_or("--log-level needs a value: debug, info, warn, error or fatal")?;
                let (name, level) = match v.split_once(":=") {
                    Some((n, l)) => (Some(n), l),
                    None => (None, v.as_str()),
                };
                let sev = Severity::parse(level).ok_or_else(|| {
                    format!("--log-level {v}: expected debug, info, warn, error or fatal")
                })?;
                match name {
                    Some(n) => {
                        out.named
                            .insert(n.replace('/', ".").trim_matches('.').to_string(), sev);
                    }
                    None => out.default = sev,
                }
            }
            _ => {}
        }
    }
    Ok(out)
}

/// The rcl logger name of a node: `/biopilot/pilot` → `biopilot.pilot`.
pub fn node_logger_name(fq_node: &str) -> String {
    fq_node.trim_matches('/').replace('/', ".")
}

struct Bucket {
    tokens: f64,
    last_ns: i64,
    suppressed: u64,
}

/// Third-party warnings that say nothing a user can act on, demoted to DEBUG:
/// (logger, part of the message).
const BENIGN: &[(&str, &str)] = &[
    // ros2-client without a ROS install (the usual case here): it works all the same.
    ("ros2_client", "ROS_DISTRO is not set"),
    // RustDDS 0.15.1 warns on every datagram above 1500 bytes (a diagnostics array, a
    // discovery burst), which the UDP stack fragments as it should.
    ("rustdds", "locator: Message size = "),
    ("rustdds", "locator_via: Message size = "),
];

/// Set at shutdown: the teardown order of RustDDS and ros2-client produces errors about
/// channels already closed; they are demoted to DEBUG from then on.
static SHUTTING_DOWN: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Called by the nodes once their summary is printed.
pub fn shutting_down() {
    SHUTTING_DOWN.store(true, Relaxed);
}

/// Third-party records: at most this many per second per crate (burst 2 s worth).
const THIRD_PARTY_PER_S: f64 = 20.0;

struct Logger {
    levels: LogLevels,
    node_logger: String,
    queue: Mutex<Option<SyncSender<RosLog>>>,
    buckets: Mutex<BTreeMap<String, Bucket>>,
    queued_dropped: AtomicU64,
}

static LOGGER: OnceLock<Logger> = OnceLock::new();
static RX: Mutex<Option<Receiver<RosLog>>> = Mutex::new(None);

/// Records waiting for `/rosout` (at about 1 kHz of warnings this is 4 s).
const QUEUE: usize = 4096;

/// Installs the process logger (once; later calls keep the first configuration).
pub fn init(levels: LogLevels, fq_node: &str) {
    let (tx, rx) = sync_channel(QUEUE);
    let logger = Logger {
        levels,
        node_logger: node_logger_name(fq_node),
        queue: Mutex::new(Some(tx)),
        buckets: Mutex::new(BTreeMap::new()),
        queued_dropped: AtomicU64::new(0),
    };
    if LOGGER.set(logger).is_ok() {
        if let Ok(mut r) = RX.lock() {
            *r = Some(rx);
        }
        let l = LOGGER.get().expect("just set");
        if log::set_logger(l).is_ok() {
            // The most verbose level any logger asks for: below it the `log` macros stop
            // at a static check, so RustDDS's many debug! lines cost nothing by default.
            let most = l
                .levels
                .named
                .values()
                .copied()
                .chain([l.levels.default])
                .min()
                .unwrap_or(Severity::Info);
            log::set_max_level(match most {
                Severity::Debug => log::LevelFilter::Debug,
                Severity::Info => log::LevelFilter::Info,
                Severity::Warn => log::LevelFilter::Warn,
                Severity::Error | Severity::Fatal => log::LevelFilter::Error,
            });
        }
    }
}

impl Logger {
    fn allowed(&self, name: &str, sev: Severity) -> bool {
        sev >= self.levels.threshold(name)
    }

    /// Rate limit of a third-party crate's records; `Some(n)` = let it through, after `n`
    /// suppressed ones.
    fn rate(&self, krate: &str, now_ns: i64) -> Option<u64> {
        let mut b = self.buckets.lock().ok()?;
        let e = b.entry(krate.to_string()).or_insert(Bucket {
            tokens: 2.0 * THIRD_PARTY_PER_S,
            last_ns: now_ns,
            suppressed: 0,
        });
        let dt = (now_ns - e.last_ns).max(0) as f64 * 1e-9;
        e.tokens = (e.tokens + dt * THIRD_PARTY_PER_S).min(2.0 * THIRD_PARTY_PER_S);
        e.last_ns = now_ns;
        if e.tokens >= 1.0 {
            e.tokens -= 1.0;
            Some(std::mem::take(&mut e.suppressed))
        } else {
            e.suppressed += 1;
            None
        }
    }

    fn emit(&self, sev: Severity, name: &str, msg: String, file: &str, line: u32, console: bool) {
        let now = crate::runtime::timing::realtime_ns();
        if console {
            use std::io::Write as _;
            let _ = writeln!(
                std::io::stderr(),
                "[{}] [{}.{:09}] [{}]: {}",
                sev.label(),
                now.div_euclid(1_000_000_000),
                now.rem_euclid(1_000_000_000),
                name,
                msg
            );
        }
        let rec = RosLog {
            stamp: Time::from_nanos(now),
            level: sev as u8,
            name: name.to_string(),
            msg,
            file: file.to_string(),
            function: String::new(),
            line,
        };
        let sent = self
            .queue
            .lock()
            .ok()
            .and_then(|q| q.as_ref().map(|tx| tx.try_send(rec).is_ok()))
            .unwrap_or(false);
        if !sent {
            self.queued_dropped.fetch_add(1, Relaxed);
        }
    }
}

impl log::Log for Logger {
    /// Cheap and permissive (no allocation): the crate's threshold; `log` decides exactly.
    fn enabled(&self, meta: &log::Metadata) -> bool {
        let krate = root(meta.target());
        let name = if krate == "biopilot" {
            self.node_logger.as_str()
        } else {
            krate
        };
        let sev = Severity::from_log(meta.level());
        sev >= self.levels.threshold(name) || !self.levels.named.is_empty()
    }

    fn log(&self, record: &log::Record) {
        let mut sev = Severity::from_log(record.level());
        let name = logger_name(record.target(), &self.node_logger);
        let krate = root(&name).to_string();
        let third_party = THIRD_PARTY.contains(&krate.as_str());
        let mut msg = record.args().to_string();
        if third_party
            && (SHUTTING_DOWN.load(Relaxed)
                || BENIGN.iter().any(|(l, m)| *l == krate && msg.contains(m)))
        {
            sev = Severity::Debug;
        }
        if !self.allowed(&name, sev) {
            return;
        }
        if third_party {
            match self.rate(&krate, crate::runtime::timing::realtime_ns()) {
                None => return,
                Some(0) => {}
                Some(n) => msg = format!("{msg} ({n} earlier {krate} messages suppressed)"),
            }
        }
        self.emit(
            sev,
            &name,
            msg,
            record.file().unwrap_or(""),
            record.line().unwrap_or(0),
            true,
        );
    }

    fn flush(&self) {}
}

/// rcl-style logger name of a `log` target: `biopilot::...` → the node's logger (with the
/// module's last part, e.g. `biopilot.pilot.qos`), `rustdds::rtps::reader` → `rustdds`.
fn logger_name(target: &str, node_logger: &str) -> String {
    let mut parts = target.split("::");
    let first = parts.next().unwrap_or(target);
    if first == "biopilot" {
        match target.rsplit("::").next() {
            Some(last) if last != "biopilot" => format!("{node_logger}.{last}"),
            _ => node_logger.to_string(),
        }
    } else {
        first.to_string()
    }
}

/// The console report (`note!`): printed as it is (whatever the level), forwarded to
/// `/rosout` at INFO when INFO is enabled for the node's logger.
pub fn note_line(line: &str) {
    {
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), "{line}");
    }
    if let Some(l) = LOGGER.get() {
        if l.allowed(&l.node_logger, Severity::Info) {
            l.emit(
                Severity::Info,
                &l.node_logger,
                line.to_string(),
                "",
                0,
                false,
            );
        }
    }
}

/// Records that could not be queued for `/rosout` (queue full or no publisher).
pub fn dropped() -> u64 {
    LOGGER.get().map_or(0, |l| l.queued_dropped.load(Relaxed))
}

/// Takes the queue's receiving end (once): the node's `/rosout` task drains it.
pub fn take_queue() -> Option<Receiver<RosLog>> {
    RX.lock().ok()?.take()
}

/// Stops queueing for `/rosout` (at shutdown, once the publisher is gone).
pub fn close_queue() {
    if let Some(l) = LOGGER.get() {
        if let Ok(mut q) = l.queue.lock() {
            q.take();
        }
    }
}

/// rcl's `/rosout` QoS: reliable, transient local, keep last 1000, lifespan 10 s.
pub fn rosout_qos() -> ros2_client::QosProfile {
    use ros2_client::qos::{Durability, History, WhenFull};
    let mut q = ros2_client::QosProfile::subscription_default()
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1000 })
        .reliability_reliable(WhenFull::Wait(std::time::Duration::from_millis(5)));
    q.lifespan = Some(std::time::Duration::from_secs(10));
    q
}

/// Drains the queue into `publish` every 20 ms until `stop` changes (then once more).
pub async fn rosout_task<F, Fut>(
    rx: Receiver<RosLog>,
    mut publish: F,
    mut stop: tokio::sync::watch::Receiver<bool>,
) where
    F: FnMut(RosLog) -> Fut,
    Fut: std::future::Future<Output = ()>,
{
    let mut tick = tokio::time::interval(std::time::Duration::from_millis(20));
    loop {
        let done = tokio::select! {
            _ = tick.tick() => false,
            _ = stop.changed() => true,
        };
        while let Ok(rec) = rx.try_recv() {
            publish(rec).await;
        }
        if done {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn argv(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn log_levels_follow_rcl_syntax() {
        let l = parse_levels(&argv(
            "node --ros-args -p a:=1 --log-level DEBUG --log-level rustdds:=info",
        ))
        .unwrap();
        assert_eq!(l.default, Severity::Debug);
        assert_eq!(l.threshold("biopilot.pilot"), Severity::Debug);
        assert_eq!(l.threshold("rustdds"), Severity::Info);
        assert_eq!(l.threshold("ros2_client"), Severity::Warn);
        let l = parse_levels(&argv(
            "node --ros-args --log-level biopilot.pilot.qos:=error",
        ))
        .unwrap();
        assert_eq!(l.threshold("biopilot.pilot.qos"), Severity::Error);
        assert_eq!(l.threshold("biopilot.pilot"), Severity::Info);
        // Outside --ros-args it is not ours.
        assert_eq!(
            parse_levels(&argv("node --log-level debug")).unwrap(),
            LogLevels::default()
        );
        let e = parse_levels(&argv("node --ros-args --log-level loud")).unwrap_err();
        assert!(e.contains("loud"), "{e}");
        assert!(parse_levels(&argv("node --ros-args --log-level")).is_err());
    }

    #[test]
    fn logger_names_follow_rcl() {
        assert_eq!(node_logger_name("/biopilot/pilot"), "biopilot.pilot");
        assert_eq!(
            logger_name("biopilot::ros::peer_check", "biopilot.pilot"),
            "biopilot.pilot.peer_check"
        );
        assert_eq!(logger_name("rustdds::rtps::reader", "x"), "rustdds");
    }

    #[test]
    fn the_wire_type_is_ros2_clients_log() {
        // Independent definitions of rcl_interfaces/msg/Log must serialize alike.
        let ours = RosLog {
            stamp: Time { sec: 5, nanosec: 7 },
            level: 30,
            name: "a.b".into(),
            msg: "m".into(),
            file: "f.rs".into(),
            function: "g".into(),
            line: 9,
        };
        let theirs = ros2_client::log::Log {
            stamp: ros2_client::builtin_interfaces::Time::new(5, 7),
            level: 30,
            name: "a.b".into(),
            msg: "m".into(),
            file: "f.rs".into(),
            function: "g".into(),
            line: 9,
        };
        assert_eq!(
            super::super::media::cdr_bytes(&ours).unwrap(),
            super::super::media::cdr_bytes(&theirs).unwrap()
        );
    }
}
