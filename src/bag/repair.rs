//! Repairing a bag whose writer was killed: the MCAP file is read as far as
//! it is whole (every completed chunk) and written again with its summary
//! and footer, and `metadata.yaml` is made to count what it holds, so tools
//! that need a finished file (rosbags, `ros2 bag info`) open it.
//!
//! The `mcap` crate reads a file without its end (`IgnoreEndMagic`) up to
//! the first record that is cut off; everything before that is kept as it
//! was (schemas, channel metadata, times, data), in file order.

use std::path::{Path, PathBuf};

use mcap::read::{MessageStream, Options};

use super::reader::mcap_path;
use super::{mcap_error, BagError, BagWriter};

/// What a repair found and did.
#[derive(Debug, Clone, PartialEq)]
pub enum Repair {
    /// The MCAP file was finished and `metadata.yaml` present: nothing done.
    Intact { file: PathBuf },
    /// The file was rewritten with the messages it held whole.
    Repaired {
        file: PathBuf,
        /// Where the damaged original was kept.
        original: PathBuf,
        messages: u64,
        /// Log time of the last message kept (ns), if any.
        last_time_ns: Option<u64>,
        /// Why reading stopped where it did (the cut-off record).
        stopped_at: String,
    },
}

/// Whether `bytes` is a finished MCAP file (end magic and a readable
/// footer).
fn finished(bytes: &[u8]) -> bool {
    bytes.ends_with(mcap::MAGIC) && mcap::read::footer(bytes).is_ok()
}

/// Repairs the bag in directory `dir` (see the module doc). The damaged file
/// is kept beside the new one with `.damaged` appended to its name.
pub fn repair(dir: &Path) -> Result<Repair, BagError> {
    if !dir.is_dir() {
        return Err(BagError::Io(
            dir.display().to_string(),
            "not a bag directory".into(),
        ));
    }
    let file = mcap_path(dir)?;
    let io = |p: &Path, e: std::io::Error| BagError::Io(p.display().to_string(), e.to_string());
    let bytes = std::fs::read(&file).map_err(|e| io(&file, e))?;
    if finished(&bytes) && dir.join("metadata.yaml").is_file() {
        return Ok(Repair::Intact { file });
    }
    let file_name = file
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| BagError::Io(file.display().to_string(), "not a UTF-8 name".into()))?
        .to_string();
    let original = dir.join(format!("{file_name}.damaged"));
    if original.exists() {
        return Err(BagError::Io(
            original.display().to_string(),
            "a kept original from an earlier repair is in the way; move it first".into(),
        ));
    }
    // Read everything that is whole before touching the file.
    let mut messages = Vec::new();
    let mut stopped_at = "the end of the data".to_string();
    let stream = MessageStream::new_with_options(&bytes, Options::IgnoreEndMagic.into())
        .map_err(mcap_error)?;
    for m in stream {
        match m {
            Ok(m) => messages.push(m),
            Err(e) => {
                stopped_at = e.to_string();
                break;
            }
        }
    }
    std::fs::rename(&file, &original).map_err(|e| io(&file, e))?;
    let mut bag = BagWriter::create_file(dir, &file_name)?;
    let mut known = std::collections::BTreeSet::new();
    for m in &messages {
        let topic = m.channel.topic.as_str();
        let type_name = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        if known.insert(m.channel.id) {
            let (encoding, schema): (&str, &[u8]) = match &m.channel.schema {
                Some(s) => (&s.encoding, &s.data),
                None => ("", &[]),
            };
            bag.add_channel(topic, type_name, encoding, schema, &m.channel.metadata)?;
        }
        bag.write_cdr(topic, type_name, m.log_time, &m.data)?;
    }
    bag.finish()?;
    Ok(Repair::Repaired {
        file,
        original,
        messages: messages.len() as u64,
        last_time_ns: messages.last().map(|m| m.log_time),
        stopped_at,
    })
}
