//! Writing rosbag2 bags with MCAP storage, as rosbag2 lays them out: a
//! directory with `<name>_0.mcap` (profile `ros2`, one channel per topic with
//! `cdr` messages, `ros2msg` schemas with their nested definitions, offered
//! QoS in the channel metadata) and `metadata.yaml` (format version 9).
//! Chunks are flushed to disk as they fill and at least every second, and
//! `metadata.yaml` is written at the start and rewritten at every flush, so
//! a killed writer leaves every completed chunk readable and a metadata file
//! that counts them ([`super::repair`] then completes the MCAP file).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::Serialize;

use super::{mcap_error, BagError};

/// History depth offered for a topic the writer was told nothing about.
pub const DEFAULT_OFFERED_DEPTH: usize = 10;

/// Target chunk size: large enough for efficient writes, small enough that
/// memory stays bounded and a kill loses at most one chunk.
const CHUNK_SIZE: u64 = 256 * 1024;

struct Channel {
    id: u16,
    type_name: String,
    /// RIHS01 hash of the type, as its channel metadata carries it.
    type_hash: String,
    /// The offered QoS profiles, as metadata.yaml lists them.
    offered: serde_yaml::Value,
    count: u64,
}

/// Serializes a message as CDR little-endian with its encapsulation header,
/// as DDS puts it on the wire and rosbag2 stores it.
pub fn to_cdr<T: Serialize>(msg: &T) -> Result<Vec<u8>, BagError> {
    let body = cdr_encoding::to_vec::<T, byteorder::LittleEndian>(msg)
        .map_err(|e| BagError::Encode(e.to_string()))?;
    let mut out = Vec::with_capacity(body.len() + 4);
    out.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
    out.extend_from_slice(&body);
    Ok(out)
}

/// An open bag.
pub struct BagWriter {
    dir: PathBuf,
    file_name: String,
    mcap: Option<mcap::Writer<BufWriter<File>>>,
    schemas: BTreeMap<String, u16>,
    channels: BTreeMap<String, Channel>,
    /// History depth each topic's publishers offer (what the bag records
    /// as the topic's offered QoS).
    offered_depths: BTreeMap<String, usize>,
    sequence: u32,
    first: Option<u64>,
    last: u64,
    last_flush: Instant,
}

impl BagWriter {
    /// Creates the bag directory (which must not exist yet, as rosbag2).
    pub fn create(dir: &Path) -> Result<BagWriter, BagError> {
        if dir.exists() {
            return Err(BagError::Exists(dir.display().to_string()));
        }
        std::fs::create_dir_all(dir)
            .map_err(|e| BagError::Io(dir.display().to_string(), e.to_string()))?;
        let stem = dir
            .file_name()
            .and_then(|s| s.to_str())
            .unwrap_or("bag")
            .to_string();
        BagWriter::create_file(dir, &format!("{stem}_0.mcap"))
    }

    /// Starts a new MCAP file `file_name` in the existing directory `dir`
    /// (replacing a file of that name) and writes `metadata.yaml` for it.
    pub fn create_file(dir: &Path, file_name: &str) -> Result<BagWriter, BagError> {
        let path = dir.join(file_name);
        let file = File::create(&path)
            .map_err(|e| BagError::Io(path.display().to_string(), e.to_string()))?;
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("drillstring_sim ", env!("CARGO_PKG_VERSION")))
            .compression(None)
            .chunk_size(Some(CHUNK_SIZE));
        let mcap = options.create(BufWriter::new(file)).map_err(mcap_error)?;
        let bag = BagWriter {
            dir: dir.to_path_buf(),
            file_name: file_name.to_string(),
            mcap: Some(mcap),
            schemas: BTreeMap::new(),
            channels: BTreeMap::new(),
            offered_depths: BTreeMap::new(),
            sequence: 0,
            first: None,
            last: 0,
            last_flush: Instant::now(),
        };
        bag.write_metadata()?;
        Ok(bag)
    }

    fn mcap(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>, BagError> {
        self.mcap.as_mut().ok_or(BagError::Closed)
    }

    fn channel(&mut self, topic: &str, type_name: &str) -> Result<u16, BagError> {
        if let Some(c) = self.channels.get(topic) {
            if c.type_name != type_name {
                return Err(BagError::TypeMismatch(
                    topic.into(),
                    c.type_name.clone(),
                    type_name.into(),
                ));
            }
            return Ok(c.id);
        }
        let text = crate::msgs::complete_definition(type_name)
            .ok_or_else(|| BagError::UnknownType(type_name.into()))?;
        let mut meta = BTreeMap::new();
        let offered = QosEntry::offered(self.offered_depth(topic));
        meta.insert("offered_qos_profiles".to_string(), offered.yaml()?);
        // As rosbag2's MCAP storage records it (Jazzy on).
        meta.insert("topic_type_hash".to_string(), type_hash(type_name));
        self.add_channel(topic, type_name, "ros2msg", text.as_bytes(), &meta)
    }

    /// Adds a channel for `topic` with its schema and channel metadata
    /// (`offered_qos_profiles`, `topic_type_hash`) as given: the node's own
    /// channels, or those of a bag being copied.
    pub fn add_channel(
        &mut self,
        topic: &str,
        type_name: &str,
        schema_encoding: &str,
        schema: &[u8],
        meta: &BTreeMap<String, String>,
    ) -> Result<u16, BagError> {
        let schema_id = match self.schemas.get(type_name) {
            Some(id) => *id,
            None => {
                let id = self
                    .mcap()?
                    .add_schema(type_name, schema_encoding, schema)
                    .map_err(mcap_error)?;
                self.schemas.insert(type_name.into(), id);
                id
            }
        };
        let offered = meta
            .get("offered_qos_profiles")
            .and_then(|y| serde_yaml::from_str::<serde_yaml::Value>(y).ok())
            .unwrap_or(serde_yaml::Value::Sequence(Vec::new()));
        let id = self
            .mcap()?
            .add_channel(schema_id, topic, "cdr", meta)
            .map_err(mcap_error)?;
        self.channels.insert(
            topic.into(),
            Channel {
                id,
                type_name: type_name.into(),
                type_hash: meta.get("topic_type_hash").cloned().unwrap_or_default(),
                offered,
                count: 0,
            },
        );
        Ok(id)
    }

    /// Records that `topic`'s publishers offer history `depth` (before its
    /// first message; otherwise [`DEFAULT_OFFERED_DEPTH`]).
    pub fn set_offered_depth(&mut self, topic: &str, depth: usize) {
        self.offered_depths.insert(topic.to_string(), depth);
    }

    fn offered_depth(&self, topic: &str) -> usize {
        self.offered_depths
            .get(topic)
            .copied()
            .unwrap_or(DEFAULT_OFFERED_DEPTH)
    }

    /// Writes one CDR message at `time_ns` (sim time, log and publish time).
    pub fn write_cdr(
        &mut self,
        topic: &str,
        type_name: &str,
        time_ns: u64,
        data: &[u8],
    ) -> Result<(), BagError> {
        let channel_id = self.channel(topic, type_name)?;
        self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.mcap()?
            .write_to_known_channel(&header, data)
            .map_err(mcap_error)?;
        if let Some(c) = self.channels.get_mut(topic) {
            c.count += 1;
        }
        self.first = Some(self.first.map_or(time_ns, |f| f.min(time_ns)));
        self.last = self.last.max(time_ns);
        if self.last_flush.elapsed() >= Duration::from_secs(1) {
            self.flush()?;
        }
        Ok(())
    }

    /// Serializes and writes a message.
    pub fn write<T: Serialize>(
        &mut self,
        topic: &str,
        type_name: &str,
        time_ns: u64,
        msg: &T,
    ) -> Result<(), BagError> {
        let data = to_cdr(msg)?;
        self.write_cdr(topic, type_name, time_ns, &data)
    }

    /// Ends the current chunk, pushes everything to the file, and brings
    /// `metadata.yaml` up to what is now in the file.
    pub fn flush(&mut self) -> Result<(), BagError> {
        self.last_flush = Instant::now();
        // The MCAP writer ends the chunk and flushes the file buffer too.
        self.mcap()?.flush().map_err(mcap_error)?;
        self.write_metadata()
    }

    /// Writes the MCAP summary and footer and `metadata.yaml`.
    pub fn finish(mut self) -> Result<PathBuf, BagError> {
        let mut mcap = self.mcap.take().ok_or(BagError::Closed)?;
        mcap.finish().map_err(mcap_error)?;
        let mut file = mcap
            .into_inner()
            .into_inner()
            .map_err(|e| BagError::Io(self.file_name.clone(), e.error().to_string()))?;
        // A full disk may only show here, when the last bytes are written.
        std::io::Write::flush(&mut file)
            .and_then(|()| file.sync_all())
            .map_err(|e| BagError::Io(self.file_name.clone(), e.to_string()))?;
        self.write_metadata()?;
        Ok(self.dir.clone())
    }

    /// Writes `metadata.yaml` for the messages written so far (through a
    /// temporary file, so a kill never leaves half of one).
    fn write_metadata(&self) -> Result<(), BagError> {
        let yaml = self.metadata_yaml()?;
        let path = self.dir.join("metadata.yaml");
        let tmp = self.dir.join(".metadata.yaml.tmp");
        std::fs::write(&tmp, yaml)
            .and_then(|()| std::fs::rename(&tmp, &path))
            .map_err(|e| BagError::Io(path.display().to_string(), e.to_string()))
    }

    /// rosbag2's `metadata.yaml` (version 9) for what has been written.
    fn metadata_yaml(&self) -> Result<String, BagError> {
        let start = self.first.unwrap_or(0);
        let duration = self.last.saturating_sub(start);
        let total: u64 = self.channels.values().map(|c| c.count).sum();
        let topics = self
            .channels
            .iter()
            .map(|(name, c)| TopicWithCount {
                topic_metadata: TopicMetadata {
                    name: name.clone(),
                    r#type: c.type_name.clone(),
                    serialization_format: "cdr".into(),
                    offered_qos_profiles: c.offered.clone(),
                    type_description_hash: c.type_hash.clone(),
                },
                message_count: c.count,
            })
            .collect();
        let info = Metadata {
            rosbag2_bagfile_information: BagInfo {
                version: 9,
                storage_identifier: "mcap".into(),
                duration: Nanos {
                    nanoseconds: duration,
                },
                starting_time: SinceEpoch {
                    nanoseconds_since_epoch: start,
                },
                message_count: total,
                topics_with_message_count: topics,
                compression_format: String::new(),
                compression_mode: String::new(),
                relative_file_paths: vec![self.file_name.clone()],
                files: vec![FileInfo {
                    path: self.file_name.clone(),
                    starting_time: SinceEpoch {
                        nanoseconds_since_epoch: start,
                    },
                    duration: Nanos {
                        nanoseconds: duration,
                    },
                    message_count: total,
                }],
                custom_data: BTreeMap::new(),
                ros_distro: "kilted".into(),
            },
        };
        serde_yaml::to_string(&info).map_err(|e| BagError::Encode(e.to_string()))
    }
}

#[derive(Serialize)]
struct Metadata {
    rosbag2_bagfile_information: BagInfo,
}

#[derive(Serialize)]
struct BagInfo {
    version: u32,
    storage_identifier: String,
    duration: Nanos,
    starting_time: SinceEpoch,
    message_count: u64,
    topics_with_message_count: Vec<TopicWithCount>,
    compression_format: String,
    compression_mode: String,
    relative_file_paths: Vec<String>,
    files: Vec<FileInfo>,
    custom_data: BTreeMap<String, String>,
    ros_distro: String,
}

#[derive(Serialize)]
struct Nanos {
    nanoseconds: u64,
}

#[derive(Serialize)]
struct SinceEpoch {
    nanoseconds_since_epoch: u64,
}

#[derive(Serialize)]
struct TopicWithCount {
    topic_metadata: TopicMetadata,
    message_count: u64,
}

#[derive(Serialize)]
struct TopicMetadata {
    name: String,
    r#type: String,
    serialization_format: String,
    offered_qos_profiles: serde_yaml::Value,
    type_description_hash: String,
}

/// One QoS profile as metadata.yaml version 9 lists it.
#[derive(Serialize)]
struct QosEntry {
    history: &'static str,
    depth: u32,
    reliability: &'static str,
    durability: &'static str,
    deadline: SecNsec,
    lifespan: SecNsec,
    liveliness: &'static str,
    liveliness_lease_duration: SecNsec,
    avoid_ros_namespace_conventions: bool,
}

#[derive(Serialize)]
struct SecNsec {
    sec: u64,
    nsec: u64,
}

impl QosEntry {
    /// The profile the node's publishers offer, with history `depth`
    /// (infinite durations as rosbag2 writes them).
    fn offered(depth: usize) -> QosEntry {
        let inf = || SecNsec {
            sec: 9_223_372_036,
            nsec: 854_775_807,
        };
        QosEntry {
            history: "keep_last",
            depth: u32::try_from(depth).unwrap_or(u32::MAX),
            reliability: "reliable",
            durability: "volatile",
            deadline: inf(),
            lifespan: inf(),
            liveliness: "automatic",
            liveliness_lease_duration: inf(),
            avoid_ros_namespace_conventions: false,
        }
    }
}

impl QosEntry {
    /// The profile as the YAML list rosbag2 puts in a channel's
    /// `offered_qos_profiles` metadata.
    fn yaml(&self) -> Result<String, BagError> {
        serde_yaml::to_string(&[self])
            .map(|s| s.trim_end().to_string())
            .map_err(|e| BagError::Mcap(format!("offered QoS: {e}")))
    }
}

#[derive(Serialize)]
struct FileInfo {
    path: String,
    starting_time: SinceEpoch,
    duration: Nanos,
    message_count: u64,
}

/// The RIHS01 hash of a recorded type (every type the writer accepts has a
/// definition, so it has a hash; empty otherwise, as rosbag2 writes for a
/// type it cannot describe).
fn type_hash(type_name: &str) -> String {
    crate::msgs::type_hash::rihs01(type_name).unwrap_or_default()
}
