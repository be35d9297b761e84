//! A reader that matches a writer late costs memory for what the writer
//! retains, not for every sample it ever wrote (the patched RustDDS GAPs the
//! retained range only).
//!
//! The node publishes bit_state, the span and stabilizer topics and /clock
//! thousands of times a second when it runs as fast as it can. Before the fix
//! each new subscriber (`ros2 topic echo`, `ros2 bag record -a`) made the
//! writer list every sequence number written so far as "not for you": after
//! a minute at full speed (~770 000 samples) one `ros2 topic echo` raised the
//! node's peak memory by 28 MB and took 0.13 s, linear in the run's length.
#![cfg(feature = "ros")]

mod common;

use std::time::Duration;

use common::dds::{participant, poll, reliable_qos, test_domain};
use rustdds::{CDRDeserializerAdapter, CDRSerializerAdapter, DomainParticipant, Topic, TopicKind};

/// Samples written before the reader exists. The old per-sample set (a
/// B-tree of 8-byte keys) grew the peak by ~18 MB here.
const WRITTEN_BEFORE: u32 = 1_000_000;

/// Peak resident memory of this process (VmHWM), in kB.
fn peak_kb() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/self/status")
}

#[test]
fn a_late_reader_costs_no_memory_per_sample_written_before_it() {
    let domain = test_domain(29);
    let qos = reliable_qos(100);
    let topic_on = |dp: &DomainParticipant| -> Topic {
        dp.create_topic(
            "late_reader_probe".into(),
            "std_msgs::msg::dds_::UInt32_".into(),
            &qos,
            TopicKind::NoKey,
        )
        .expect("topic")
    };
    let dp = participant(domain);
    let writer = dp
        .create_publisher(&qos)
        .expect("publisher")
        .create_datawriter_no_key::<u32, CDRSerializerAdapter<u32>>(&topic_on(&dp), None)
        .expect("writer");
    // The reader's participant exists (and is discovered) from the start:
    // only the reader itself comes late.
    let other = participant(domain);
    let other_topic = topic_on(&other);
    let subscriber = other.create_subscriber(&qos).expect("subscriber");
    for i in 0..WRITTEN_BEFORE {
        writer.write(i, None).expect("write with no reader matched");
    }
    // Let the event loop take what was written (it trims to the KeepLast
    // depth as it goes) before the baseline.
    std::thread::sleep(Duration::from_millis(500));
    let before = peak_kb();

    let mut reader = subscriber
        .create_datareader_no_key::<u32, CDRDeserializerAdapter<u32>>(&other_topic, None)
        .expect("reader");
    // Bounded wait for the first sample written after the match: the reader
    // is matched and the pre-match range has been GAPed by then.
    let got = poll(Duration::from_secs(20), || {
        writer.write(WRITTEN_BEFORE, None).expect("write");
        let mut got = None;
        while let Ok(Some(s)) = reader.take_next_sample() {
            got = Some(s.into_value());
        }
        got
    });
    assert_eq!(
        got,
        Some(WRITTEN_BEFORE),
        "the late reader got no new sample within 20 s"
    );
    // What a late reader may cost: its proxy and the retained (<= 100)
    // samples, well under 1 MB (0 kB measured); 8 MB is far below the
    // per-sample cost (18 MB measured without the fix) and far above
    // allocator noise.
    let grown = peak_kb().saturating_sub(before);
    eprintln!("peak memory grew by {grown} kB when one reader matched");
    assert!(
        grown < 8 * 1024,
        "peak memory grew by {grown} kB when one reader matched"
    );
}
