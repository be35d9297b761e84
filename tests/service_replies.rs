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

mod common;

use std::time::Duration;

use common::dds::{participant, poll, reliable_qos, test_domain};
use ros2_client::{Context, NodeName, NodeOptions, ParameterValue};
use rustdds::DataWriterStatus;
use rustdds::{
    rpc::SampleIdentity, with_key::WriteOptionsBuilder, CDRDeserializerAdapter,
    CDRSerializerAdapter, SequenceNumber, StatusEvented, TopicKind,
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

#[test]
fn a_reply_reaches_a_reply_reader_discovered_after_the_request() {
    let domain = test_domain(17);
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
    let qos = reliable_qos(10);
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
    let matched = poll(Duration::from_secs(20), || {
        let mut matched = false;
        while let Some(status) = writer.try_recv_status() {
            if let DataWriterStatus::PublicationMatched { current, .. } = status {
                matched |= current.count() > 0;
            }
        }
        matched.then_some(())
    });
    assert!(
        matched.is_some(),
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

    let reply = poll(Duration::from_secs(10), || {
        match reader.take_next_sample() {
            Ok(Some(sample))
                if sample.sample_info().related_sample_identity() == Some(identity) =>
            {
                Some(sample.into_value())
            }
            _ => None,
        }
    })
    .expect("no reply within 10 s of creating the reply reader");
    assert!(
        reply.result.names.iter().any(|n| n == "probe.value"),
        "{reply:?}"
    );
}
