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
    /// Topic remappings `from:=to` (of the node's own relative names).
    pub remaps: Vec<(String, String)>,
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

usage: drillstring_node [--status] [--ros-args [--params-file FILE] [-p KEY:=VALUE]...
                                        [-r __ns:=/NAMESPACE] [-r __node:=NAME] [-r FROM:=TO]]

  --status            print a one-line live status on stderr
  --params-file FILE  ROS 2 params YAML (section `<node name>:` or `/**:`)
  -p KEY:=VALUE       override one parameter (YAML value)
  -r __ns:=/NS        namespace (default /drillstring)
  -r __node:=NAME     node name (default drillstring_sim)
  -r FROM:=TO         remap a topic or service name of the node
Environment: ROS_DOMAIN_ID (default 0), ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
keeps all traffic on the loopback interface.";

impl NodeArgs {
    pub fn parse(args: &[String]) -> Result<NodeArgs, ArgsError> {
        let mut out = NodeArgs {
            namespace: "/drillstring".into(),
            node_name: "drillstring_sim".into(),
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
                            out.namespace = if to.len() > 1 {
                                to.trim_end_matches('/').into()
                            } else {
                                "/".into()
                            };
                        }
                        "__node" | "__name" => out.node_name = to.into(),
                        _ => out.remaps.push((from.into(), to.into())),
                    }
                    i += 1;
                }
                (true, "--log-level" | "--enclave") => i += 1,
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
}
