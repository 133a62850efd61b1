//! The run's streamed files, outputs.mcap and events.jsonl, written on a thread of their own in
//! frame order, so encoding and compressing one frame overlaps planning the next.

use super::files::AtomicLines;
use super::outputs::{FrameMessages, Outputs};
use super::run::{io, ReplayError};
use crate::planner::vgraph::global::GraphEvent;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

/// Frames that may wait for the writer: enough to ride out a slow frame, few enough that a
/// stalled disk holds back the planner instead of filling memory.
const QUEUE: usize = 4;

/// One frame's share of the streamed files.
pub struct FrameRecord {
    pub index: u64,
    pub events: Vec<GraphEvent>,
    pub messages: FrameMessages,
}

pub struct Recorder {
    queue: Option<SyncSender<FrameRecord>>,
    writer: Option<JoinHandle<Result<(), ReplayError>>>,
}

/// One line of events.jsonl: the frame index, then the event's own fields.
fn event_line(frame: u64, event: &GraphEvent) -> String {
    let mut line = serde_json::json!({ "frame": frame });
    if let (Some(obj), Ok(serde_json::Value::Object(fields))) =
        (line.as_object_mut(), serde_json::to_value(event))
    {
        obj.extend(fields);
    }
    line.to_string()
}

fn write_all(
    records: Receiver<FrameRecord>,
    mut outputs: Outputs,
    mut events: AtomicLines,
    events_path: PathBuf,
) -> Result<(), ReplayError> {
    for record in records {
        for event in &record.events {
            events
                .line(&event_line(record.index, event))
                .map_err(io(&events_path))?;
        }
        outputs.write(record.messages)?;
    }
    events.finish().map_err(io(&events_path))?;
    outputs.finish()?;
    Ok(())
}

impl Recorder {
    /// Creates both files in `run_dir` (under temporary names until `finish`).
    pub fn create(run_dir: &Path) -> Result<Recorder, ReplayError> {
        let outputs = Outputs::create(&run_dir.join("outputs.mcap"))?;
        let events_path = run_dir.join("events.jsonl");
        let events = AtomicLines::create(&events_path).map_err(io(&events_path))?;
        let (queue, records) = sync_channel(QUEUE);
        let writer = std::thread::Builder::new()
            .name("airfar-recorder".into())
            .spawn(move || write_all(records, outputs, events, events_path))
            .map_err(io(run_dir))?;
        Ok(Recorder {
            queue: Some(queue),
            writer: Some(writer),
        })
    }

    /// Queues one frame; waits while the writer is `QUEUE` frames behind.
    pub fn record(&mut self, record: FrameRecord) -> Result<(), ReplayError> {
        let sent = self.queue.as_ref().is_some_and(|q| q.send(record).is_ok());
        if sent {
            Ok(())
        } else {
            // The writer stopped early: its error is the one to report.
            self.join()
        }
    }

    /// Writes what is queued and gives both files their names.
    pub fn finish(mut self) -> Result<(), ReplayError> {
        self.join()
    }

    fn join(&mut self) -> Result<(), ReplayError> {
        match self.stop() {
            Some(Ok(result)) => result,
            Some(Err(panic)) => std::panic::resume_unwind(panic),
            None => Ok(()),
        }
    }

    /// Closes the queue and waits for the writer, once.
    fn stop(&mut self) -> Option<std::thread::Result<Result<(), ReplayError>>> {
        self.queue = None;
        self.writer.take().map(JoinHandle::join)
    }
}

impl Drop for Recorder {
    /// An unfinished run (an error elsewhere) still stops the writer before returning.
    fn drop(&mut self) {
        let _ = self.stop();
    }
}
