//! SROS2: a node secured by an enclave of a keystore made as sros2 makes it
//! (scripts/make_keystore.sh) talks to a peer authenticated by the same
//! keystore and to no one else.
//!
//! The peers are RustDDS participants: the PyPI Fast DDS under rclpy has no
//! DDS Security, so an rclpy peer cannot be secured here (docs/reliability.md).
#![cfg(feature = "ros")]

mod common;

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use common::dds::{poll, reliable_qos, test_domain};
use rustdds::{
    no_key::DataReader, CDRDeserializerAdapter, DomainParticipant, DomainParticipantBuilder,
    DomainParticipantSecurityConfigFiles, TopicKind,
};
use serde::Deserialize;

/// rosgraph_msgs/Clock.
#[derive(Deserialize, Debug)]
struct Clock {
    sec: i32,
    _nanosec: u32,
}

/// The std_msgs/Header that starts a drillstring_sim/BitState (the rest of
/// the sample is not read).
#[derive(Deserialize, Debug)]
struct Header {
    _sec: i32,
    _nanosec: u32,
    frame_id: String,
}

/// The node, stopped (SIGKILL) when dropped.
struct Node(Child);

impl Drop for Node {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn make_enclave(keystore: &Path, enclave: &str, role: &str, namespace: &str) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/make_keystore.sh");
    let out = Command::new(script)
        .args([
            keystore.to_str().expect("utf-8 path"),
            enclave,
            role,
            namespace,
        ])
        .output()
        .expect("running scripts/make_keystore.sh");
    assert!(
        out.status.success(),
        "make_keystore.sh: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn peer(domain: u16, enclave: Option<&Path>) -> DomainParticipant {
    let mut b =
        DomainParticipantBuilder::new(domain).with_only_networks([std::net::Ipv4Addr::LOCALHOST]);
    if let Some(dir) = enclave {
        b = b.builtin_security(
            DomainParticipantSecurityConfigFiles::with_ros_default_names(dir, String::new()),
        );
    }
    b.build().expect("a DDS participant on loopback")
}

fn reader<T: serde::de::DeserializeOwned + 'static>(
    dp: &DomainParticipant,
    topic: &str,
    type_name: &str,
) -> DataReader<T, CDRDeserializerAdapter<T>> {
    let qos = reliable_qos(10);
    let topic = dp
        .create_topic(
            topic.to_string(),
            type_name.to_string(),
            &qos,
            TopicKind::NoKey,
        )
        .expect("topic");
    dp.create_subscriber(&qos)
        .expect("subscriber")
        .create_datareader_no_key(&topic, None)
        .expect("reader")
}

fn clock_reader(dp: &DomainParticipant) -> DataReader<Clock, CDRDeserializerAdapter<Clock>> {
    reader(dp, "rt/clock", "rosgraph_msgs::msg::dds_::Clock_")
}

/// The newest sim time a reader has been sent, if any.
fn newest(reader: &mut DataReader<Clock, CDRDeserializerAdapter<Clock>>) -> Option<i32> {
    let mut last = None;
    while let Ok(Some(s)) = reader.take_next_sample() {
        last = Some(s.value().sec);
    }
    last
}

#[test]
fn a_secured_node_talks_to_a_secured_peer_and_not_to_an_open_one() {
    let domain = test_domain(23);
    let keystore = common::tmp("keystore");
    make_enclave(&keystore, "/rig/sim", "node", "/rig");
    make_enclave(&keystore, "/rig/peer", "peer", "/rig");

    let node = Node(
        Command::new(env!("CARGO_BIN_EXE_drillstring_node"))
            .args(["--ros-args", "--enclave", "/rig/sim", "--params-file"])
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("params/default.yaml"))
            .args(["-r", "__ns:=/rig"])
            .env("ROS_DOMAIN_ID", domain.to_string())
            .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
            .env("ROS_SECURITY_ENABLE", "true")
            .env("ROS_SECURITY_STRATEGY", "Enforce")
            .env("ROS_SECURITY_KEYSTORE", &keystore)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starting the node"),
    );

    // The authenticated peer: the handshake, then /clock moving.
    let secured = peer(domain, Some(&keystore.join("enclaves/rig/peer")));
    let mut secured_clock = clock_reader(&secured);
    let first = poll(Duration::from_secs(30), || newest(&mut secured_clock));
    assert!(
        first.is_some(),
        "the secured peer got no /clock from the secured node in 30 s"
    );

    // And the node's own outputs, in its namespace.
    let mut bits = reader::<Header>(
        &secured,
        "rt/rig/bit_state",
        "drillstring_sim::msg::dds_::BitState_",
    );
    let frame = poll(Duration::from_secs(10), || {
        bits.take_next_sample()
            .ok()
            .flatten()
            .map(|s| s.value().frame_id.clone())
    });
    assert!(
        frame.is_some_and(|f| !f.is_empty()),
        "the secured peer got no bit state"
    );

    // An open peer beside it: governance allows no unauthenticated
    // participant, so the node never matches it. 3 s is many times the
    // loopback discovery (~0.1 s) and the node is publishing all along (the
    // secured peer keeps receiving).
    let open = peer(domain, None);
    let mut open_clock = clock_reader(&open);
    let got = poll(Duration::from_secs(3), || newest(&mut open_clock));
    assert!(
        got.is_none(),
        "an unauthenticated peer read the secured node's /clock"
    );
    assert!(
        poll(Duration::from_secs(10), || newest(&mut secured_clock)).is_some(),
        "the secured peer stopped receiving"
    );
    drop(node);
    let _ = std::fs::remove_dir_all(&keystore);
}
