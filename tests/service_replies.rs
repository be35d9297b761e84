//! Service replies reach a requester whose reply reader is discovered after
//! its request arrived (the patched ros2-client server waits for the match).
//!
//! A ROS client announces its request writer and its reply reader separately;
//! the server may take the request before it knows the reader. The reply
//! writer is VOLATILE, so a reply written then was never sent to that reader
//! and the call hung (seen as `ros2 param get` timing out now and then). Here a
//! hand-made client on RustDDS makes that order certain: it sends a
//! `list_parameters` request and only then creates its reply reader.
#![cfg(feature = "ros")]

use std::time::{Duration, Instant};

use ros2_client::{Context, NodeName, NodeOptions, ParameterValue};
use rustdds::DataWriterStatus;
use rustdds::{
    policy, rpc::SampleIdentity, with_key::WriteOptionsBuilder, CDRDeserializerAdapter,
    CDRSerializerAdapter, DomainParticipantBuilder, QosPolicyBuilder, SequenceNumber,
    StatusEvented, TopicKind,
};
use serde::{Deserialize, Serialize};

#[derive(Serialize, Debug)]
struct ListRequest {
    prefixes: Vec<String>,
    depth: u64,
}

#[derive(Deserialize, Debug)]
struct ListResult {
    names: Vec<String>,
    _prefixes: Vec<String>,
}

#[derive(Deserialize, Debug)]
struct ListResponse {
    result: ListResult,
}

/// A domain of this test run's own (loopback only), away from the rclpy run's.
fn domain() -> u16 {
    std::env::var("DRILLSTRING_TEST_DOMAIN")
        .ok()
        .and_then(|d| d.parse::<u16>().ok())
        .map_or(1 + (std::process::id() % 200) as u16, |d| {
            (d + 17) % 200 + 1
        })
}

fn participant(domain: u16) -> rustdds::DomainParticipant {
    DomainParticipantBuilder::new(domain)
        .with_only_networks([std::net::Ipv4Addr::LOCALHOST])
        .build()
        .expect("a DDS participant on loopback")
}

#[test]
fn a_reply_reaches_a_reply_reader_discovered_after_the_request() {
    let domain = domain();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .expect("tokio runtime");

    // The server: a ros2-client node with its parameter services.
    let context = Context::from_domain_participant(participant(domain)).expect("context");
    let options = NodeOptions::new()
        .enable_rosout(false)
        .start_parameter_services(true)
        .declare_parameter("probe.value", ParameterValue::Integer(7));
    let mut node = context
        .new_node(NodeName::new("/", "reply_probe").expect("name"), options)
        .expect("node");
    let spinner = node.spinner().expect("spinner");
    runtime.spawn(spinner.spin());

    // The client, by hand: request writer now, reply reader later.
    let client = participant(domain);
    let qos = QosPolicyBuilder::new()
        .reliability(policy::Reliability::Reliable {
            max_blocking_time: rustdds::Duration::from_millis(100),
        })
        .durability(policy::Durability::Volatile)
        .history(policy::History::KeepLast { depth: 10 })
        .build();
    let request_topic = client
        .create_topic(
            "rq/reply_probe/list_parametersRequest".into(),
            "rcl_interfaces::srv::dds_::ListParameters_Request_".into(),
            &qos,
            TopicKind::NoKey,
        )
        .expect("request topic");
    let reply_topic = client
        .create_topic(
            "rr/reply_probe/list_parametersReply".into(),
            "rcl_interfaces::srv::dds_::ListParameters_Response_".into(),
            &qos,
            TopicKind::NoKey,
        )
        .expect("reply topic");
    let publisher = client.create_publisher(&qos).expect("publisher");
    let subscriber = client.create_subscriber(&qos).expect("subscriber");
    let writer = publisher
        .create_datawriter_no_key::<ListRequest, CDRSerializerAdapter<ListRequest>>(
            &request_topic,
            None,
        )
        .expect("request writer");

    // Wait (bounded) until the server's request reader is matched.
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut matched = false;
    while !matched && Instant::now() < deadline {
        while let Some(status) = writer.try_recv_status() {
            if let DataWriterStatus::PublicationMatched { current, .. } = status {
                matched |= current.count() > 0;
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(
        matched,
        "the server's request reader was not matched within 20 s"
    );

    // The request names the client's request writer, as non-Fast-DDS clients
    // do; the server then takes any reader of this participant as the
    // requester's.
    let identity = SampleIdentity {
        writer_guid: rustdds::RTPSEntity::guid(&writer),
        sequence_number: SequenceNumber::new(1),
    };
    writer
        .write_with_options(
            ListRequest {
                prefixes: vec![],
                depth: 0,
            },
            WriteOptionsBuilder::new()
                .related_sample_identity(identity)
                .build(),
        )
        .expect("request written");

    // The server has the request (and without the fix, has answered into the
    // void) long before this: loopback delivers in well under a millisecond.
    std::thread::sleep(Duration::from_millis(500));
    let mut reader = subscriber
        .create_datareader_no_key::<ListResponse, CDRDeserializerAdapter<ListResponse>>(
            &reply_topic,
            None,
        )
        .expect("reply reader");

    let deadline = Instant::now() + Duration::from_secs(10);
    let mut reply = None;
    while reply.is_none() && Instant::now() < deadline {
        if let Ok(Some(sample)) = reader.take_next_sample() {
            if sample.sample_info().related_sample_identity() == Some(identity) {
                reply = Some(sample.into_value());
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let reply = reply.expect("no reply within 10 s of creating the reply reader");
    assert!(
        reply.result.names.iter().any(|n| n == "probe.value"),
        "{reply:?}"
    );
}
