//! A killed recording is repaired: every message the file held whole
//! (at least every whole chunk) comes back, in order and unchanged, in a finished MCAP file
//! with a metadata.yaml that counts them; a finished bag is left alone.

use std::path::PathBuf;

use drillstring_sim::bag::repair::{repair, Repair};
use drillstring_sim::bag::{read_messages, BagWriter};
use drillstring_sim::msgs;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ds_repair_{}_{}", name, std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Writes `n` torque messages 1 ms apart into a bag at `dir`, flushing (as
/// the recorder does each second) every `every` messages; returns, after
/// each flush, the file's size and how many messages it then held.
fn write_flushed(dir: &std::path::Path, n: u32, every: u32) -> (BagWriter, Vec<(u64, usize)>) {
    let mut bag = BagWriter::create(dir).unwrap();
    let file = dir.join(format!(
        "{}_0.mcap",
        dir.file_name().unwrap().to_str().unwrap()
    ));
    let mut marks = Vec::new();
    for i in 0..n {
        let m = msgs::SurfaceTorque {
            torque: f64::from(i) * 0.5,
            ..Default::default()
        };
        bag.write(
            "/drillstring/surface_torque",
            msgs::SurfaceTorque::TYPE_NAME,
            u64::from(i) * 1_000_000,
            &m,
        )
        .unwrap();
        if (i + 1) % every == 0 {
            bag.flush().unwrap();
            marks.push((std::fs::metadata(&file).unwrap().len(), (i + 1) as usize));
        }
    }
    (bag, marks)
}

fn metadata_count(dir: &std::path::Path) -> u64 {
    let text = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
    let y: serde_yaml::Value = serde_yaml::from_str(&text).unwrap();
    y["rosbag2_bagfile_information"]["message_count"]
        .as_u64()
        .unwrap()
}

#[test]
fn a_killed_bag_keeps_every_whole_chunk_after_repair() {
    // The reference: the same messages in a finished bag.
    let whole = tmp("whole");
    let (bag, _) = write_flushed(&whole, 1000, 100);
    bag.finish().unwrap();
    let all = read_messages(&whole).unwrap();
    assert_eq!(all.len(), 1000);

    // A writer that stops without finishing (what a kill leaves): the
    // metadata counts what the last flush made durable.
    let killed = tmp("killed");
    let (bag, marks) = write_flushed(&killed, 1000, 100);
    std::mem::forget(bag);
    assert_eq!(metadata_count(&killed), 1000);
    let file = killed.join(format!(
        "{}_0.mcap",
        killed.file_name().unwrap().to_str().unwrap()
    ));
    let bytes = std::fs::read(&file).unwrap();
    // Cut the file inside the seventh chunk, as a kill mid-write would.
    let cut = (marks[5].0 + marks[6].0) / 2;
    std::fs::write(&file, &bytes[..cut as usize]).unwrap();
    assert!(read_messages(&killed).is_err() || read_messages(&killed).unwrap().len() < 1000);

    // At least every chunk that was whole; the chunks are uncompressed, so
    // the whole records of the cut chunk may come back too, never more.
    let whole_chunks = marks
        .iter()
        .filter(|(size, _)| *size <= cut)
        .map(|m| m.1)
        .max()
        .unwrap();
    let kept = match repair(&killed).unwrap() {
        Repair::Repaired {
            messages, original, ..
        } => {
            assert!(original.is_file(), "the damaged original is kept");
            messages as usize
        }
        r => panic!("expected a repair, got {r:?}"),
    };
    assert!(
        (whole_chunks..=marks[6].1).contains(&kept),
        "{kept} kept, {whole_chunks} in whole chunks"
    );
    let back = read_messages(&killed).unwrap();
    assert_eq!(back.len(), kept);
    assert_eq!(
        back[..],
        all[..kept],
        "the kept messages are the first ones, unchanged"
    );
    assert_eq!(metadata_count(&killed), kept as u64);
    // The repaired file is finished: a second repair finds nothing to do.
    assert!(matches!(repair(&killed).unwrap(), Repair::Intact { .. }));
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&killed);
}

#[test]
fn repair_refuses_what_is_not_a_bag_directory() {
    let missing = tmp("missing");
    let e = repair(&missing).unwrap_err().to_string();
    assert!(e.contains("not a bag directory"), "{e}");
}
