//! The node's SROS2 settings, read from `ROS_SECURITY_*` and `--enclave` as
//! rcl reads them, and the decision they force before any DDS traffic: under
//! `Enforce` a node that cannot secure itself refuses to start, naming why;
//! under `Permissive` it runs unsecured and says so.
//!
//! rcl's rules (rcl/src/rcl/security.c): security is on when
//! `ROS_SECURITY_ENABLE` is exactly `true`; the strategy is `Enforce` when
//! `ROS_SECURITY_STRATEGY` is exactly `Enforce`, permissive otherwise; the
//! enclave is `ROS_SECURITY_ENCLAVE_OVERRIDE`, else the `--enclave` argument,
//! else `/`; its files are under `$ROS_SECURITY_KEYSTORE/enclaves<enclave>`.
//! The files rmw needs there are [`ENCLAVE_FILES`].
//!
//! A complete enclave secures the node with RustDDS's DDS Security plugins
//! (authentication, access control, encryption: [`Setup::Secured`] gives
//! the directory to load); what the plugins make of its files is
//! checked when the participant is built (docs/reliability.md, "Security").

use std::path::{Path, PathBuf};

use thiserror::Error;

/// The files rmw reads from an enclave directory (rmw_security_common).
pub const ENCLAVE_FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// How a missing or unusable security setup is handled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// Refuse to run unsecured.
    Enforce,
    /// Run unsecured, with a warning.
    Permissive,
}

/// The security settings of one node.
#[derive(Debug, Clone, PartialEq)]
pub struct Security {
    pub enabled: bool,
    pub strategy: Strategy,
    pub keystore: Option<PathBuf>,
    /// The enclave's ROS name (absolute, e.g. `/` or `/rig/sim`).
    pub enclave: String,
}

/// How the node runs, as its security settings decide.
#[derive(Debug, Clone, PartialEq)]
pub enum Setup {
    /// Security is off.
    Open,
    /// Secured with the files of this enclave directory.
    Secured(PathBuf),
    /// Security is on but cannot be had; running open under `Permissive`,
    /// with this warning.
    Unsecured(String),
}

/// Why the node refuses to start.
#[derive(Debug, Error, Clone, PartialEq)]
#[error(
    "security (ROS_SECURITY_STRATEGY=Enforce): {0}; the node does not run unsecured under Enforce"
)]
pub struct SecurityError(pub String);

impl Security {
    /// The settings from the environment (`env` looks a variable up) and the
    /// `--enclave` argument, if given.
    pub fn from_env(env: impl Fn(&str) -> Option<String>, enclave_arg: Option<&str>) -> Security {
        let enclave = env("ROS_SECURITY_ENCLAVE_OVERRIDE")
            .filter(|s| !s.is_empty())
            .or_else(|| enclave_arg.map(str::to_string))
            .unwrap_or_else(|| "/".to_string());
        Security {
            enabled: env("ROS_SECURITY_ENABLE").as_deref() == Some("true"),
            strategy: if env("ROS_SECURITY_STRATEGY").as_deref() == Some("Enforce") {
                Strategy::Enforce
            } else {
                Strategy::Permissive
            },
            keystore: env("ROS_SECURITY_KEYSTORE")
                .filter(|s| !s.is_empty())
                .map(PathBuf::from),
            enclave,
        }
    }

    /// How the node runs: [`Setup::Open`] with security off,
    /// [`Setup::Secured`] with a complete enclave, [`Setup::Unsecured`] (a
    /// warning) when it cannot be secured under `Permissive`; an error
    /// naming the cause under `Enforce`.
    pub fn check(&self) -> Result<Setup, SecurityError> {
        if !self.enabled {
            return Ok(Setup::Open);
        }
        match (self.enclave(), self.strategy) {
            (Ok(dir), _) => Ok(Setup::Secured(dir)),
            (Err(problem), Strategy::Enforce) => Err(SecurityError(problem)),
            (Err(problem), Strategy::Permissive) => Ok(Setup::Unsecured(format!(
                "security is enabled but {problem}; running unsecured (ROS_SECURITY_STRATEGY is not Enforce)"
            ))),
        }
    }

    /// The enclave directory with every file rmw reads, or the first reason
    /// there is none, as a user fixes them: the keystore, the enclave, then
    /// its files.
    fn enclave(&self) -> Result<PathBuf, String> {
        let Some(keystore) = &self.keystore else {
            return Err("ROS_SECURITY_KEYSTORE is not set".to_string());
        };
        if !self.enclave.starts_with('/') || self.enclave.contains("//") {
            return Err(format!(
                "enclave {:?} is not an absolute ROS name (e.g. / or /rig/sim)",
                self.enclave
            ));
        }
        let dir = enclave_dir(keystore, &self.enclave);
        if !dir.is_dir() {
            return Err(format!(
                "no enclave {} in keystore {}: {} is not a directory",
                self.enclave,
                keystore.display(),
                dir.display()
            ));
        }
        let missing: Vec<&str> = ENCLAVE_FILES
            .iter()
            .copied()
            .filter(|f| !dir.join(f).is_file())
            .collect();
        if !missing.is_empty() {
            return Err(format!(
                "enclave {} lacks {} (in {})",
                self.enclave,
                missing.join(", "),
                dir.display()
            ));
        }
        Ok(dir)
    }
}

/// `$keystore/enclaves/<enclave without its leading slash>`.
pub fn enclave_dir(keystore: &Path, enclave: &str) -> PathBuf {
    let mut dir = keystore.join("enclaves");
    for part in enclave.split('/').filter(|p| !p.is_empty()) {
        dir.push(part);
    }
    dir
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(vars: &[(&str, &str)], enclave: Option<&str>) -> Security {
        let vars: Vec<(String, String)> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        Security::from_env(
            |k| vars.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone()),
            enclave,
        )
    }

    #[test]
    fn off_unless_enable_is_exactly_true() {
        for v in ["", "1", "TRUE", "yes"] {
            assert!(!with(&[("ROS_SECURITY_ENABLE", v)], None).enabled, "{v}");
        }
        assert_eq!(with(&[], None).check(), Ok(Setup::Open));
    }

    #[test]
    fn enforce_refuses_and_names_each_missing_piece() {
        let enforce = [
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Enforce"),
        ];
        let e = with(&enforce, None).check().unwrap_err().to_string();
        assert!(e.contains("ROS_SECURITY_KEYSTORE is not set"), "{e}");

        let root = std::env::temp_dir().join(format!("ds_keystore_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let mut vars = enforce.to_vec();
        let ks = root.display().to_string();
        vars.push(("ROS_SECURITY_KEYSTORE", &ks));
        let e = with(&vars, Some("/rig/sim"))
            .check()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("no enclave /rig/sim") && e.contains("enclaves/rig/sim"),
            "{e}"
        );

        let dir = enclave_dir(&root, "/rig/sim");
        std::fs::create_dir_all(&dir).unwrap();
        for f in &ENCLAVE_FILES[..4] {
            std::fs::write(dir.join(f), "x").unwrap();
        }
        let e = with(&vars, Some("/rig/sim"))
            .check()
            .unwrap_err()
            .to_string();
        assert!(e.contains("lacks governance.p7s, permissions.p7s"), "{e}");

        for f in &ENCLAVE_FILES[4..] {
            std::fs::write(dir.join(f), "x").unwrap();
        }
        // Complete: the node is secured with it (whether the files are
        // good is for the DDS Security plugins to say).
        let complete = with(&vars, Some("/rig/sim"));
        assert_eq!(complete.check(), Ok(Setup::Secured(dir.clone())));
        // The override wins over the argument, as in rcl.
        vars.push(("ROS_SECURITY_ENCLAVE_OVERRIDE", "/other"));
        let e = with(&vars, Some("/rig/sim"))
            .check()
            .unwrap_err()
            .to_string();
        assert!(e.contains("no enclave /other"), "{e}");
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn permissive_runs_unsecured_with_a_warning() {
        let s = with(
            &[
                ("ROS_SECURITY_ENABLE", "true"),
                ("ROS_SECURITY_STRATEGY", "Permissive"),
                ("ROS_SECURITY_KEYSTORE", "/nonexistent"),
            ],
            None,
        );
        let Ok(Setup::Unsecured(w)) = s.check() else {
            panic!("not unsecured: {:?}", s.check());
        };
        assert!(
            w.contains("running unsecured") && w.contains("/nonexistent"),
            "{w}"
        );
    }
}
