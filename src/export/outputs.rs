//! The layers' polygons of chosen frames, read from a run's outputs.mcap without loading it
//! whole: only the chunks whose time range holds a wanted stamp are decompressed, one at a time.

use super::ExportError;
use crate::bag::msgs::{Decoded, MessageType};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

pub const POLYGON_TOPIC: &str = "/airfar/polygons";

/// A polygon edge in the map, at its layer's height.
pub type Segment = ([f64; 3], [f64; 3]);

/// The polygon segments of each of `stamps` that the run's outputs.mcap holds.
pub fn polygons_at(
    dir: &Path,
    stamps: &BTreeSet<u64>,
) -> Result<BTreeMap<u64, Vec<Segment>>, ExportError> {
    let file = dir.join("outputs.mcap");
    let mut out: BTreeMap<u64, Vec<Segment>> = BTreeMap::new();
    if !file.is_file() || stamps.is_empty() {
        return Ok(out);
    }
    let bad = |e: &dyn std::fmt::Display| {
        ExportError::Input(format!(
            "{}: not a readable MCAP file ({e})",
            file.display()
        ))
    };
    let bytes = std::fs::read(&file).map_err(ExportError::io(&file))?;
    let summary = mcap::Summary::read(&bytes)
        .map_err(|e| bad(&e))?
        .ok_or_else(|| bad(&"it has no summary section"))?;
    for index in &summary.chunk_indexes {
        let range = index.message_start_time..=index.message_end_time;
        if stamps.range(range).next().is_none() {
            continue;
        }
        for message in summary.stream_chunk(&bytes, index).map_err(|e| bad(&e))? {
            let message = message.map_err(|e| bad(&e))?;
            if message.channel.topic != POLYGON_TOPIC || !stamps.contains(&message.log_time) {
                continue;
            }
            let decoded =
                Decoded::decode(MessageType::MarkerArray, &message.data).map_err(|e| {
                    ExportError::Input(format!(
                        "{}: topic {POLYGON_TOPIC}, message at {} ns: not a MarkerArray ({e})",
                        file.display(),
                        message.log_time
                    ))
                })?;
            let Decoded::MarkerArray(array) = decoded else {
                continue;
            };
            let segments = out.entry(message.log_time).or_default();
            for marker in &array.markers {
                for pair in marker.points.chunks_exact(2) {
                    let p = |q: &crate::bag::msgs::Point| [q.x, q.y, q.z];
                    segments.push((p(&pair[0]), p(&pair[1])));
                }
            }
        }
    }
    Ok(out)
}
