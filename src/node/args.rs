//! Command-line arguments of the node, ROS style: the node's own flags,
//! then `--ros-args` with `--params-file F`, `-p key:=value`,
//! `-r __ns:=/x`, `-r __node:=y` (ros2-client parses none of these itself).

use thiserror::Error;

/// What the node was asked to do.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NodeArgs {
    pub params_files: Vec<String>,
    pub overrides: Vec<String>,
    /// Namespace (absolute), default `/drillstring`.
    pub namespace: String,
    /// Node name, default `drillstring_sim`.
    pub node_name: String,
    /// Print a one-line live status on stderr.
    pub status: bool,
    /// Managed (lifecycle) mode: start unconfigured and serve the lifecycle
    /// services.
    pub lifecycle: bool,
    /// Topic remappings `from:=to` (of the node's own relative names).
    pub remaps: Vec<(String, String)>,
    /// The SROS2 enclave (`--enclave /name`), if given.
    pub enclave: Option<String>,
}

/// A refused argument.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ArgsError {
    #[error("{flag} needs a value")]
    Missing { flag: String },
    #[error("argument `{arg}`: {reason}")]
    Invalid { arg: String, reason: String },
    #[error("help")]
    Help,
}

pub const USAGE: &str = "\
drillstring_node: the drillstring simulator as a ROS 2 node

usage: drillstring_node [--status] [--lifecycle] [--ros-args [--params-file FILE] [-p KEY:=VALUE]...
                                        [-r __ns:=/NAMESPACE] [-r __node:=NAME] [-r FROM:=TO]
                                        [--enclave /NAME]]

  --status            print a one-line live status on stderr
  --lifecycle         managed node: start unconfigured, serve ~/change_state,
                      ~/get_state, ... (configure, activate runs the sim)
  --params-file FILE  ROS 2 params YAML (section `<node name>:` or `/**:`)
  -p KEY:=VALUE       override one parameter (YAML value)
  -r __ns:=/NS        namespace (default /drillstring)
  -r __node:=NAME     node name (default drillstring_sim)
  -r FROM:=TO         remap a topic or service name of the node
  --enclave /NAME     SROS2 enclave (see ROS_SECURITY_* below)
Environment: ROS_DOMAIN_ID (default 0), ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
keeps all traffic on the loopback interface. ROS_SECURITY_ENABLE,
ROS_SECURITY_STRATEGY, ROS_SECURITY_KEYSTORE, ROS_SECURITY_ENCLAVE_OVERRIDE
as in rcl: under Enforce the node refuses to start when it cannot secure
itself (this build has no DDS Security support, so it always refuses then).";

impl NodeArgs {
    pub fn parse(args: &[String]) -> Result<NodeArgs, ArgsError> {
        let mut out = NodeArgs {
            namespace: crate::params::NODE_NAMESPACE.into(),
            node_name: crate::params::NODE_NAME.into(),
            ..Default::default()
        };
        let mut ros = false;
        let mut i = 0;
        let value = |i: usize, flag: &str| -> Result<String, ArgsError> {
            args.get(i + 1)
                .cloned()
                .ok_or(ArgsError::Missing { flag: flag.into() })
        };
        while i < args.len() {
            let a = args[i].as_str();
            match (ros, a) {
                (_, "--ros-args") => ros = true,
                (true, "--") => ros = false,
                (false, "--status") => out.status = true,
                (false, "--lifecycle") => out.lifecycle = true,
                (false, "-h" | "--help") => return Err(ArgsError::Help),
                (true, "--params-file") => {
                    out.params_files.push(value(i, a)?);
                    i += 1;
                }
                (true, "-p" | "--param") => {
                    let kv = value(i, a)?;
                    if !kv.contains(":=") {
                        return Err(ArgsError::Invalid {
                            arg: kv,
                            reason: "a parameter override is KEY:=VALUE".into(),
                        });
                    }
                    out.overrides.push(kv);
                    i += 1;
                }
                (true, "-r" | "--remap") => {
                    let kv = value(i, a)?;
                    let (from, to) = kv.split_once(":=").ok_or(ArgsError::Invalid {
                        arg: kv.clone(),
                        reason: "a remapping is FROM:=TO".into(),
                    })?;
                    match from {
                        "__ns" => {
                            if !to.starts_with('/') {
                                return Err(ArgsError::Invalid {
                                    arg: kv.clone(),
                                    reason: "the namespace must be absolute (start with /)".into(),
                                });
                            }
                            let ns: String = if to.len() > 1 {
                                to.trim_end_matches('/').into()
                            } else {
                                "/".into()
                            };
                            check_namespace(&ns).map_err(|reason| ArgsError::Invalid {
                                arg: kv.clone(),
                                reason,
                            })?;
                            out.namespace = ns;
                        }
                        "__node" | "__name" => {
                            check_token(to).map_err(|reason| ArgsError::Invalid {
                                arg: kv.clone(),
                                reason: format!("node name: {reason}"),
                            })?;
                            out.node_name = to.into()
                        }
                        _ => out.remaps.push((from.into(), to.into())),
                    }
                    i += 1;
                }
                (true, "--enclave" | "-e") => {
                    out.enclave = Some(value(i, a)?);
                    i += 1;
                }
                (true, "--log-level") => i += 1,
                (true, other) if other.starts_with("--log") => {}
                (_, other) => {
                    return Err(ArgsError::Invalid {
                        arg: other.into(),
                        reason: if ros {
                            "not a ROS argument this node understands".into()
                        } else {
                            "unknown option (ROS arguments go after --ros-args)".into()
                        },
                    })
                }
            }
            i += 1;
        }
        Ok(out)
    }

    /// The node's fully qualified name, e.g. `/drillstring/drillstring_sim`.
    pub fn fully_qualified(&self) -> String {
        if self.namespace == "/" {
            format!("/{}", self.node_name)
        } else {
            format!("{}/{}", self.namespace, self.node_name)
        }
    }

    /// A topic name after remapping.
    pub fn remap(&self, name: &str) -> String {
        self.remaps
            .iter()
            .find(|(from, _)| from == name)
            .map(|(_, to)| to.clone())
            .unwrap_or_else(|| name.to_string())
    }
}

/// One token of a ROS name: letters, digits and underscores, not starting
/// with a digit, no double underscore (rmw's rules; the DDS library panics
/// on some names it does not check).
fn check_token(t: &str) -> Result<(), String> {
    if t.is_empty() {
        return Err("an empty name token (as in `//`) is not allowed".into());
    }
    if t.starts_with(|c: char| c.is_ascii_digit()) {
        return Err(format!("`{t}` starts with a digit"));
    }
    if let Some(c) = t
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
    {
        return Err(format!(
            "`{t}` holds {c:?}: allowed are letters, digits and underscores"
        ));
    }
    if t.contains("__") {
        return Err(format!("`{t}` holds a double underscore"));
    }
    Ok(())
}

/// An absolute namespace: `/` or `/tok(/tok)*`.
fn check_namespace(ns: &str) -> Result<(), String> {
    if ns == "/" {
        return Ok(());
    }
    ns.strip_prefix('/')
        .ok_or_else(|| "the namespace must be absolute (start with /)".to_string())?
        .split('/')
        .try_for_each(check_token)
        .map_err(|e| format!("namespace `{ns}`: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<NodeArgs, ArgsError> {
        NodeArgs::parse(&s.split_whitespace().map(String::from).collect::<Vec<_>>())
    }

    #[test]
    fn ros_arguments_are_understood() {
        let a = parse("--status --ros-args --params-file p.yaml -p string.segments:=60 -r __ns:=/rig2 -r __node:=sim -r bit_state:=bit").unwrap();
        assert!(a.status);
        assert_eq!(a.params_files, vec!["p.yaml"]);
        assert_eq!(a.overrides, vec!["string.segments:=60"]);
        assert_eq!(a.fully_qualified(), "/rig2/sim");
        assert_eq!(a.remap("bit_state"), "bit");
        assert!(parse("--ros-args -p novalue").is_err());
        assert!(parse("--ros-args -r __ns:=relative").is_err());
        assert!(parse("--bogus").is_err());
    }

    #[test]
    fn malformed_namespaces_and_names_are_refused_with_the_reason() {
        for (arg, needle) in [
            ("__ns:=/a//b", "empty name token"),
            ("__ns:=/a/1b", "starts with a digit"),
            ("__ns:=/a-b", "allowed are letters"),
            ("__ns:=/a__b", "double underscore"),
            ("__node:=x.y", "allowed are letters"),
        ] {
            let e = parse(&format!("--ros-args -r {arg}"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{arg}: {e}");
        }
        assert_eq!(
            parse("--ros-args -r __ns:=/a/b_c/").unwrap().namespace,
            "/a/b_c"
        );
    }
}
