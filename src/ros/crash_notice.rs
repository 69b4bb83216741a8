//! Fast failure detection for the nodes' DDS participant (issue 17).
//!
//! A peer keeps a dead participant matched until its lease runs out. RustDDS 0.15.1
//! announces a fixed lease of 50 s (`Discovery::spdp_publish`: 5 x its 10 s SPDP period;
//! neither is configurable), so after a `kill -9` a reliable KeepAll writer on the other
//! side waits ~50 s for acknowledgements from a reader that no longer exists.
//!
//! What the nodes do instead: announce the death of their participant themselves, with
//! the SPDP "disposed + unregistered" sample a participant sends when it is deleted
//! (RTPS 2.3 §8.5.3, §9.6.4.9; what RustDDS sends on a clean shutdown), on the same
//! destinations as the participant's own SPDP (the SPDP multicast group and the same-host
//! unicast discovery ports). Peers then drop the participant and its readers at once.
//! It is sent
//! - by a **guardian**: a small child process (the node's own binary with
//!   [`GUARDIAN_FLAG`], in its own process group) that holds the read end of a pipe whose
//!   write end only the node has. When the node dies, however it dies (panic, abort,
//!   `kill -9`, OOM killer), the pipe reaches end-of-file and the guardian sends the
//!   notice and exits; on a clean stop the node tells it to exit without sending
//!   (RustDDS announces that shutdown itself);
//! - at the **restart** of a node whose guardian died with it (e.g. the whole process
//!   group or cgroup was killed): each node records its participant's GUID in a state
//!   file (`$XDG_RUNTIME_DIR/biopilot/` or `/tmp/biopilot-<uid>/`, one per node name and
//!   domain) and, on start, sends the notice for the previous participant of the same name
//!   if the process that owned it is gone.
//!
//! Only participants this node created are ever disposed. The lease still governs what a
//! notice cannot reach: a host that loses power or a network partition (50 s).
use std::io::{Read, Write};
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, UdpSocket};
use std::os::fd::{FromRawFd, OwnedFd};
use std::path::PathBuf;
use std::sync::Mutex;

/// argv[1] that turns a node binary into the guardian of its parent.
pub const GUARDIAN_FLAG: &str = "--biopilot-crash-notice-guardian";

/// RTPS vendor id of RustDDS (Atostek), whose participant the notice speaks for.
const VENDOR_RUSTDDS: [u8; 2] = [0x01, 0x12];

/// Same-host participant indices the notice is sent to (RustDDS probes 12; Cyclone's
/// loopback configuration of the harness allows 30).
const LOCAL_PARTICIPANT_SLOTS: u16 = 32;

/// The byte a cleanly stopping node writes so that its guardian exits silently.
const CLEAN_STOP: u8 = b'x';

/// The RTPS message announcing that the participant `guid_prefix` is gone: an INFO_TS
/// and a DATA of the SPDP built-in writer with the key only (K flag), inline QoS
/// PID_KEY_HASH + PID_STATUS_INFO (disposed | unregistered), payload PL_CDR_LE with
/// PID_PARTICIPANT_GUID. `sn` is the sequence number (any value; SPDP readers take
/// every sample) and `unix_s` the source timestamp.
pub fn spdp_dispose_message(guid_prefix: [u8; 12], sn: u32, unix_s: u32) -> Vec<u8> {
    let mut guid = [0u8; 16];
    guid[..12].copy_from_slice(&guid_prefix);
    guid[12..].copy_from_slice(&[0x00, 0x00, 0x01, 0xc1]); // ENTITYID_PARTICIPANT
    let mut m = Vec::with_capacity(128);
    // Header: "RTPS", protocol 2.3, vendor, GUID prefix of the source participant.
    m.extend_from_slice(b"RTPS");
    m.extend_from_slice(&[2, 3]);
    m.extend_from_slice(&VENDOR_RUSTDDS);
    m.extend_from_slice(&guid_prefix);
    // INFO_TS (0x09), little endian, 8 octets: seconds and fraction.
    m.extend_from_slice(&[0x09, 0x01]);
    m.extend_from_slice(&8u16.to_le_bytes());
    m.extend_from_slice(&unix_s.to_le_bytes());
    m.extend_from_slice(&0u32.to_le_bytes());
    // DATA (0x15): E (little endian) | Q (inline QoS) | K (serialized key).
    let mut body = Vec::with_capacity(96);
    body.extend_from_slice(&0u16.to_le_bytes()); // extraFlags
    body.extend_from_slice(&16u16.to_le_bytes()); // octetsToInlineQos
    body.extend_from_slice(&[0x00, 0x01, 0x00, 0xc7]); // reader: SPDP built-in reader
    body.extend_from_slice(&[0x00, 0x01, 0x00, 0xc2]); // writer: SPDP built-in writer
    body.extend_from_slice(&0i32.to_le_bytes()); // writerSN high
    body.extend_from_slice(&sn.to_le_bytes()); // writerSN low
    let param = |b: &mut Vec<u8>, pid: u16, value: &[u8]| {
        b.extend_from_slice(&pid.to_le_bytes());
        b.extend_from_slice(&(value.len() as u16).to_le_bytes());
        b.extend_from_slice(value);
    };
    param(&mut body, 0x0070, &guid); // PID_KEY_HASH
    param(&mut body, 0x0071, &[0, 0, 0, 0x03]); // PID_STATUS_INFO: disposed | unregistered
    param(&mut body, 0x0001, &[]); // PID_SENTINEL
    body.extend_from_slice(&[0x00, 0x03, 0x00, 0x00]); // PL_CDR_LE encapsulation
    param(&mut body, 0x0050, &guid); // PID_PARTICIPANT_GUID
    param(&mut body, 0x0001, &[]); // PID_SENTINEL
    m.extend_from_slice(&[0x15, 0x01 | 0x02 | 0x08]);
    m.extend_from_slice(&(body.len() as u16).to_le_bytes());
    m.extend_from_slice(&body);
    m
}

/// Where RustDDS sends its own SPDP for `domain_id`: the SPDP multicast group
/// 239.255.0.1:7400+250d and the same-host unicast discovery ports 7410+250d+2i
/// (RTPS 2.3 §9.6.1.1 default port numbers).
pub fn destinations(domain_id: u16) -> Vec<SocketAddr> {
    let base = 7400u16 + 250 * domain_id;
    let mut d = vec![SocketAddr::V4(SocketAddrV4::new(
        Ipv4Addr::new(239, 255, 0, 1),
        base,
    ))];
    for i in 0..LOCAL_PARTICIPANT_SLOTS {
        d.push(SocketAddr::V4(SocketAddrV4::new(
            Ipv4Addr::LOCALHOST,
            base + 10 + 2 * i,
        )));
    }
    d
}

/// Sends the notice for `guid_prefix` three times (SPDP is best effort) to every
/// destination; errors (no route, no multicast) are ignored, each destination is tried.
pub fn announce_death(guid_prefix: [u8; 12], domain_id: u16) {
    let Ok(sock) = UdpSocket::bind((Ipv4Addr::UNSPECIFIED, 0)) else {
        return;
    };
    let _ = sock.set_multicast_loop_v4(true);
    let unix_s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as u32)
        .unwrap_or(0);
    let dest = destinations(domain_id);
    for round in 0..3u32 {
        let msg = spdp_dispose_message(guid_prefix, unix_s.wrapping_add(round), unix_s);
        for d in &dest {
            let _ = sock.send_to(&msg, d);
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex12(s: &str) -> Option<[u8; 12]> {
    if s.len() != 24 || !s.is_ascii() {
        return None;
    }
    let mut out = [0u8; 12];
    for (i, o) in out.iter_mut().enumerate() {
        *o = u8::from_str_radix(&s[2 * i..2 * i + 2], 16).ok()?;
    }
    Some(out)
}

/// The guardian's main (argv after [`GUARDIAN_FLAG`]: GUID prefix in hex, domain id).
/// Waits for its parent's death on stdin; returns the exit code.
pub fn guardian_main(args: &[String]) -> i32 {
    let (Some(prefix), Some(domain)) = (
        args.first().and_then(|s| unhex12(s)),
        args.get(1).and_then(|s| s.parse::<u16>().ok()),
    ) else {
        return 2;
    };
    // Terminal signals are the node's business; the guardian only watches the pipe.
    // SAFETY: setting dispositions of this single-threaded process to SIG_IGN.
    unsafe {
        libc::signal(libc::SIGINT, libc::SIG_IGN);
        libc::signal(libc::SIGHUP, libc::SIG_IGN);
        libc::signal(libc::SIGQUIT, libc::SIG_IGN);
        libc::signal(libc::SIGTERM, libc::SIG_IGN);
    }
    let mut byte = [0u8; 1];
    let clean = loop {
        match std::io::stdin().read(&mut byte) {
            Ok(0) => break false,
            Ok(_) if byte[0] == CLEAN_STOP => break true,
            Ok(_) => continue,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(_) => break false,
        }
    };
    if !clean {
        announce_death(prefix, domain);
    }
    0
}

/// The node's end of its guardian's pipe.
static GUARDIAN: Mutex<Option<std::fs::File>> = Mutex::new(None);

/// Starts the guardian for the participant `guid_prefix` on `domain_id` and records it in
/// the node's state file (after announcing the death of a previous participant of the same
/// node whose process is gone). Failures are returned as notes: the node runs without.
pub fn arm(guid_prefix: [u8; 12], domain_id: u16, node_key: &str) -> Vec<String> {
    let mut notes = Vec::new();
    if let Some(note) = dispose_previous(guid_prefix, domain_id, node_key) {
        notes.push(note);
    }
    match spawn_guardian(guid_prefix, domain_id) {
        Ok(f) => {
            if let Ok(mut g) = GUARDIAN.lock() {
                *g = Some(f);
            }
        }
        Err(e) => notes.push(format!(
            "crash notice: cannot start the guardian ({e}); peers will hold a crashed node \
             for the 50 s DDS lease"
        )),
    }
    notes
}

/// A clean stop: the guardian exits without a notice (RustDDS announces the shutdown).
pub fn disarm() {
    if let Ok(mut g) = GUARDIAN.lock() {
        if let Some(mut f) = g.take() {
            let _ = f.write_all(&[CLEAN_STOP]);
        }
    }
}

fn spawn_guardian(guid_prefix: [u8; 12], domain_id: u16) -> std::io::Result<std::fs::File> {
    use std::os::unix::process::CommandExt;
    let exe = std::env::current_exe()?;
    let mut fds = [0 as libc::c_int; 2];
    // SAFETY: pipe2 writes two descriptors into the array; both are owned below.
    if unsafe { libc::pipe2(fds.as_mut_ptr(), libc::O_CLOEXEC) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    // SAFETY: fresh descriptors from pipe2, each owned once.
    let (read_end, write_end) =
        unsafe { (OwnedFd::from_raw_fd(fds[0]), OwnedFd::from_raw_fd(fds[1])) };
    let child = std::process::Command::new(exe)
        .arg(GUARDIAN_FLAG)
        .arg(hex(&guid_prefix))
        .arg(domain_id.to_string())
        .stdin(std::process::Stdio::from(read_end))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        // Its own process group: a signal to the node's group does not reach it.
        .process_group(0)
        .spawn()?;
    // Reap it whenever it exits, so it never lingers as a zombie of a long-running node.
    std::thread::Builder::new()
        .name("crash-notice".into())
        .spawn(move || {
            let mut child = child;
            let _ = child.wait();
        })?;
    Ok(std::fs::File::from(write_end))
}

/// The state directory: `$XDG_RUNTIME_DIR/biopilot`, else `/tmp/biopilot-<uid>`.
fn state_dir() -> PathBuf {
    match std::env::var_os("XDG_RUNTIME_DIR").filter(|v| !v.is_empty()) {
        Some(d) => PathBuf::from(d).join("biopilot"),
        // SAFETY: getuid has no preconditions.
        None => PathBuf::from(format!("/tmp/biopilot-{}", unsafe { libc::getuid() })),
    }
}

fn state_file(domain_id: u16, node_key: &str) -> PathBuf {
    let name: String = node_key
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect();
    state_dir().join(format!("d{domain_id}{name}.participant"))
}

/// Start time of process `pid` (field 22 of /proc/PID/stat), to tell a live owner from a
/// reused pid.
fn process_start(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may contain spaces.
    let rest = &stat[stat.rfind(')')? + 2..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

/// Announces the death of the previous participant recorded for this node if its process
/// is gone, then records ours. Returns a note when a notice was sent.
fn dispose_previous(guid_prefix: [u8; 12], domain_id: u16, node_key: &str) -> Option<String> {
    let path = state_file(domain_id, node_key);
    let mut note = None;
    if let Ok(text) = std::fs::read_to_string(&path) {
        let f: Vec<&str> = text.split_whitespace().collect();
        if let [pid, start, prefix] = f[..] {
            let alive = match (pid.parse::<u32>(), start.parse::<u64>()) {
                (Ok(p), Ok(s)) => process_start(p) == Some(s),
                _ => false,
            };
            if let (false, Some(old)) = (alive, unhex12(prefix)) {
                if old != guid_prefix {
                    announce_death(old, domain_id);
                    note = Some(format!(
                        "crash notice: announced the end of this node's previous participant \
                         {prefix} (process {pid} is gone)"
                    ));
                }
            }
        }
    }
    let me = std::process::id();
    if let Some(start) = process_start(me) {
        let dir = state_dir();
        if std::fs::create_dir_all(&dir).is_ok() {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
            let _ = crate::model_file::write_atomic(
                &path,
                format!("{me} {start} {}\n", hex(&guid_prefix)).as_bytes(),
            );
        }
    }
    note
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dispose_message_has_the_rtps_layout() {
        let prefix = [0x01, 0x12, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12];
        let m = spdp_dispose_message(prefix, 7, 1_700_000_000);
        assert_eq!(&m[..4], b"RTPS");
        assert_eq!(&m[8..20], &prefix);
        // INFO_TS then DATA, whose length field covers exactly the rest.
        assert_eq!(m[20], 0x09);
        let data = 20 + 4 + 8;
        assert_eq!(m[data], 0x15);
        assert_eq!(m[data + 1], 0x0b, "E | Q | K");
        let len = u16::from_le_bytes([m[data + 2], m[data + 3]]) as usize;
        assert_eq!(data + 4 + len, m.len());
        // Sequence number low word, then the key hash = the participant GUID.
        let body = data + 4;
        assert_eq!(
            u32::from_le_bytes(m[body + 16..body + 20].try_into().unwrap()),
            7
        );
        assert_eq!(&m[body + 20..body + 24], &[0x70, 0x00, 16, 0]);
        assert_eq!(&m[body + 24..body + 36], &prefix);
        assert_eq!(&m[body + 36..body + 40], &[0, 0, 1, 0xc1]);
        // Status info: disposed | unregistered.
        assert_eq!(&m[body + 40..body + 48], &[0x71, 0, 4, 0, 0, 0, 0, 3]);
        // Every submessage is 4-byte aligned.
        assert_eq!(m.len() % 4, 0);
    }

    #[test]
    fn destinations_follow_the_default_ports() {
        let d = destinations(1);
        assert_eq!(d[0].to_string(), "239.255.0.1:7650");
        assert_eq!(d[1].to_string(), "127.0.0.1:7660");
        assert_eq!(d[2].to_string(), "127.0.0.1:7662");
        assert_eq!(d.len(), 1 + LOCAL_PARTICIPANT_SLOTS as usize);
    }

    #[test]
    fn guid_prefixes_round_trip_through_hex() {
        let p = [0xab, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 0xff];
        assert_eq!(unhex12(&hex(&p)), Some(p));
        assert_eq!(unhex12("zz"), None);
        assert_eq!(guardian_main(&["nothex".into(), "0".into()]), 2);
    }

    #[test]
    fn a_live_process_is_recognized_by_its_start_time() {
        let me = std::process::id();
        let start = process_start(me).expect("own /proc entry");
        assert_eq!(process_start(me), Some(start));
        assert_eq!(process_start(u32::MAX), None);
    }
}
