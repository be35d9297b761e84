//! Reading the messages of a rosbag2 MCAP bag (a bag directory or a `.mcap`
//! file): topic, type, log time and CDR data of each message, in file order,
//! and CDR decoding into the message types.

use std::path::Path;

use serde::de::DeserializeOwned;

use super::{mcap_error, BagError};

/// One message of a bag.
#[derive(Debug, Clone, PartialEq)]
pub struct BagMessage {
    pub topic: String,
    pub type_name: String,
    /// Log time (ns): sim time for bags the simulator wrote.
    pub time_ns: u64,
    /// CDR data with its 4-byte encapsulation header.
    pub data: Vec<u8>,
}

impl BagMessage {
    /// Decodes the CDR data (little- or big-endian encapsulation).
    pub fn decode<T: DeserializeOwned>(&self) -> Result<T, BagError> {
        if self.data.len() < 4 {
            return Err(BagError::Decode(
                self.topic.clone(),
                "shorter than the CDR header".into(),
            ));
        }
        let body = &self.data[4..];
        let r = match self.data[1] {
            0x01 => cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(body),
            0x00 => cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body),
            k => {
                return Err(BagError::Decode(
                    self.topic.clone(),
                    format!("unknown CDR encapsulation {k:#x}"),
                ))
            }
        };
        r.map(|(v, _)| v)
            .map_err(|e| BagError::Decode(self.topic.clone(), e.to_string()))
    }
}

/// The `.mcap` file of a bag directory, or the path itself if it is a file.
pub fn mcap_path(path: &Path) -> Result<std::path::PathBuf, BagError> {
    if path.is_file() {
        return Ok(path.to_path_buf());
    }
    let entries = std::fs::read_dir(path)
        .map_err(|e| BagError::Io(path.display().to_string(), e.to_string()))?;
    let mut files: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().and_then(|x| x.to_str()) == Some("mcap"))
        .collect();
    files.sort();
    files.into_iter().next().ok_or_else(|| {
        BagError::Io(
            path.display().to_string(),
            "no .mcap file in the bag directory".into(),
        )
    })
}

/// Every message of the bag, in file order.
pub fn read_messages(path: &Path) -> Result<Vec<BagMessage>, BagError> {
    let file = mcap_path(path)?;
    let bytes = std::fs::read(&file)
        .map_err(|e| BagError::Io(file.display().to_string(), e.to_string()))?;
    let stream = mcap::MessageStream::new(&bytes).map_err(mcap_error)?;
    let mut out = Vec::new();
    for m in stream {
        let m = m.map_err(mcap_error)?;
        out.push(BagMessage {
            topic: m.channel.topic.clone(),
            type_name: m
                .channel
                .schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default(),
            time_ns: m.log_time,
            data: m.data.into_owned(),
        });
    }
    Ok(out)
}
