//! ROS 2 security settings (SROS2), read as rcl reads them, and the nodes' answer: they
//! cannot honour DDS Security, so they **fail closed** where rcl would refuse to start
//! (issue 17; docs/pilot_node.md "Security").
//!
//! rcl (`rcl/src/rcl/security.c`): security is on when `ROS_SECURITY_ENABLE` is exactly
//! `true`; the strategy is `Enforce` when `ROS_SECURITY_STRATEGY` is exactly `Enforce`, else
//! permissive; the node's security files are in `<ROS_SECURITY_KEYSTORE>/enclaves/<enclave>`,
//! the enclave being `ROS_SECURITY_ENCLAVE_OVERRIDE`, else `--enclave`, else `/`. With
//! Enforce and no such directory rcl refuses to start; permissive runs unsecured.
//!
//! This build's DDS stack (RustDDS 0.15.1 without its `security` feature) has no
//! authentication, access control or encryption, so with Enforce the nodes refuse to start
//! whether or not the keystore exists, and say which keystore and enclave were asked for;
//! permissive starts with a warning that the node runs unsecured.
use std::path::{Path, PathBuf};

/// The files an SROS2 enclave holds (`ros2 security create_enclave`).
pub const ENCLAVE_FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// What the environment asks for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SecurityRequest {
    pub enforce: bool,
    /// `ROS_SECURITY_KEYSTORE`, if set and non-empty.
    pub keystore: Option<PathBuf>,
    pub enclave: String,
}

impl SecurityRequest {
    /// The enclave directory, if a keystore is named.
    pub fn enclave_dir(&self) -> Option<PathBuf> {
        self.keystore.as_ref().map(|k| {
            k.join("enclaves")
                .join(self.enclave.trim_start_matches('/'))
        })
    }

    /// Where the keystore stands: missing, incomplete (which file), or complete.
    pub fn keystore_state(&self) -> String {
        let Some(keystore) = &self.keystore else {
            return "ROS_SECURITY_KEYSTORE is not set".into();
        };
        let dir = self.enclave_dir().unwrap_or_default();
        if !keystore.is_dir() {
            return format!("keystore {} does not exist", keystore.display());
        }
        if !dir.is_dir() {
            return format!(
                "keystore {}: no enclave \"{}\" ({} is missing)",
                keystore.display(),
                self.enclave,
                dir.display()
            );
        }
        let missing: Vec<&str> = ENCLAVE_FILES
            .iter()
            .copied()
            .filter(|f| !Path::new(&dir).join(f).is_file())
            .collect();
        if missing.is_empty() {
            format!(
                "keystore {}, enclave \"{}\" ({}) is complete",
                keystore.display(),
                self.enclave,
                dir.display()
            )
        } else {
            format!(
                "keystore {}, enclave \"{}\": {} missing in {}",
                keystore.display(),
                self.enclave,
                missing.join(", "),
                dir.display()
            )
        }
    }
}

/// Reads the request from `env` (a variable look-up) and the `--enclave` argument;
/// `None` when security is off.
pub fn request(
    env: impl Fn(&str) -> Option<String>,
    enclave_arg: Option<&str>,
) -> Option<SecurityRequest> {
    if env("ROS_SECURITY_ENABLE").as_deref() != Some("true") {
        return None;
    }
    let enclave = env("ROS_SECURITY_ENCLAVE_OVERRIDE")
        .filter(|e| !e.is_empty())
        .or_else(|| enclave_arg.map(str::to_string))
        .unwrap_or_else(|| "/".into());
    Some(SecurityRequest {
        enforce: env("ROS_SECURITY_STRATEGY").as_deref() == Some("Enforce"),
        keystore: env("ROS_SECURITY_KEYSTORE")
            .filter(|k| !k.is_empty())
            .map(PathBuf::from),
        enclave,
    })
}

/// The nodes' decision: `Err` (refuse to start, the message names the keystore) with
/// Enforce, `Ok(Some(warning))` with permissive security, `Ok(None)` when security is off.
pub fn decide(who: &str, req: Option<&SecurityRequest>) -> Result<Option<String>, String> {
    let Some(req) = req else {
        return Ok(None);
    };
    let state = req.keystore_state();
    if req.enforce {
        Err(format!(
            "ROS_SECURITY_ENABLE=true with ROS_SECURITY_STRATEGY=Enforce, but {who} cannot \
             honour DDS Security (its DDS stack, RustDDS 0.15.1, is built without security \
             plugins; see docs/pilot_node.md \"Security\"), so it refuses to start \
             unsecured. {state}."
        ))
    } else {
        Ok(Some(format!(
            "WARNING: ROS_SECURITY_ENABLE=true with a permissive strategy: {who} has no DDS \
             Security and runs UNSECURED ({state}); set ROS_SECURITY_STRATEGY=Enforce to \
             refuse instead"
        )))
    }
}

/// [`decide`] from the process environment and the `--enclave` argument.
pub fn check_environment(who: &str, enclave_arg: Option<&str>) -> Result<Option<String>, String> {
    let req = request(|k| std::env::var(k).ok(), enclave_arg);
    decide(who, req.as_ref())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| m.get(k).cloned()
    }

    #[test]
    fn off_unless_exactly_true() {
        assert_eq!(request(env(&[]), None), None);
        assert_eq!(request(env(&[("ROS_SECURITY_ENABLE", "TRUE")]), None), None);
        assert_eq!(decide("pilot_node", None), Ok(None));
    }

    #[test]
    fn enforce_without_a_keystore_refuses_naming_it() {
        let r = request(
            env(&[
                ("ROS_SECURITY_ENABLE", "true"),
                ("ROS_SECURITY_STRATEGY", "Enforce"),
            ]),
            None,
        )
        .unwrap();
        let e = decide("pilot_node", Some(&r)).unwrap_err();
        assert!(e.contains("ROS_SECURITY_KEYSTORE is not set"), "{e}");
        let r = request(
            env(&[
                ("ROS_SECURITY_ENABLE", "true"),
                ("ROS_SECURITY_STRATEGY", "Enforce"),
                ("ROS_SECURITY_KEYSTORE", "/no/such/keystore"),
            ]),
            Some("/biopilot/pilot"),
        )
        .unwrap();
        assert_eq!(
            r.enclave_dir().unwrap(),
            PathBuf::from("/no/such/keystore/enclaves/biopilot/pilot")
        );
        let e = decide("pilot_node", Some(&r)).unwrap_err();
        assert!(e.contains("/no/such/keystore does not exist"), "{e}");
    }

    #[test]
    fn enforce_refuses_even_a_complete_keystore_and_permissive_warns() {
        let dir = tempfile::tempdir().unwrap();
        let enclave = dir.path().join("enclaves/biopilot/pilot");
        std::fs::create_dir_all(&enclave).unwrap();
        for f in ENCLAVE_FILES {
            std::fs::write(enclave.join(f), "x").unwrap();
        }
        let keystore = dir.path().display().to_string();
        let vars = [
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Enforce"),
            ("ROS_SECURITY_KEYSTORE", keystore.as_str()),
            ("ROS_SECURITY_ENCLAVE_OVERRIDE", "/biopilot/pilot"),
        ];
        let r = request(env(&vars), Some("/ignored")).unwrap();
        assert!(r.keystore_state().contains("is complete"));
        let e = decide("pilot_node", Some(&r)).unwrap_err();
        assert!(e.contains(&keystore) && e.contains("refuses"), "{e}");
        std::fs::remove_file(enclave.join("governance.p7s")).unwrap();
        assert!(r.keystore_state().contains("governance.p7s missing"));
        let permissive = SecurityRequest {
            enforce: false,
            ..r
        };
        let w = decide("pilot_node", Some(&permissive)).unwrap().unwrap();
        assert!(w.contains("UNSECURED"), "{w}");
    }
}
