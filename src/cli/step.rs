//! `airfar step`: a prompt for walking a flight frame by frame. It reads commands from stdin,
//! so a session can be scripted as well as typed.

use super::input::{load_config, BadInput};
use super::replay::FrameArgs;
use airfar::bag::Bag;
use airfar::planner::{Frame, Planner, StepReport};
use airfar::replay::run::write_checkpoint;
use airfar::replay::trace::{describe, EventLine};
use airfar::replay::Frames;
use clap::Args;
use std::io::{BufRead, IsTerminal, Write};
use std::path::Path;

#[derive(Debug, Args)]
pub struct StepArgs {
    #[command(flatten)]
    frames: FrameArgs,
}

const HELP: &str =
    "commands: n [K] (next K frames), goto F, show, show vertex ID, events, save DIR, help, quit";

struct Session<'a> {
    frames: Frames<'a>,
    planner: Planner,
    last: Option<(Frame, StepReport)>,
}

impl Session<'_> {
    /// Steps one frame; false at the end of the bag.
    fn next(&mut self) -> anyhow::Result<bool> {
        match self.frames.next() {
            Some(frame) => {
                let frame = frame?;
                let report = self.planner.step(&frame);
                self.last = Some((frame, report));
                Ok(true)
            }
            None => Ok(false),
        }
    }

    fn summary(&self) -> String {
        let Some((frame, r)) = &self.last else {
            return "no frame yet (n steps one)".into();
        };
        let path = match &r.search {
            Some(s) => format!(
                ", path {:.2} m ({:.2} m before refinement, {})",
                s.refined_len,
                s.initial_len,
                serde_json::to_string(&s.outcome)
                    .unwrap_or_default()
                    .trim_matches('"')
            ),
            None => ", no goal".into(),
        };
        let p = frame.robot;
        format!(
            "frame {} stamp {} ns: robot ({:.2}, {:.2}, {:.2}), {} layers, {} polygons, {} vertices, {} edges, {} events{path}, fingerprint {:016x}",
            frame.index, frame.stamp_ns, p.x, p.y, p.z, r.layers.layers, r.layers.polygons,
            r.vertices, r.edges, r.events.len(), r.fingerprint
        )
    }

    fn vertex(&self, id: u64) -> String {
        let Some(v) = self.planner.graph.vertices.get(&id) else {
            return format!("no vertex {id} in the graph now");
        };
        let edges: Vec<String> = self
            .planner
            .graph
            .edges
            .iter()
            .filter(|(a, b)| *a == id || *b == id)
            .map(|(a, b)| (if *a == id { b } else { a }).to_string())
            .collect();
        format!(
            "vertex {id}: layer {}, ({:.3}, {:.3}, {:.3}), {}, made in frame {}, {} observations, {} misses, edges to [{}]",
            v.layer,
            v.position.x,
            v.position.y,
            v.position.z,
            serde_json::to_string(&v.kind).unwrap_or_default().trim_matches('"'),
            v.created_frame,
            v.observations.len(),
            v.misses,
            edges.join(", ")
        )
    }

    fn events(&self) -> Vec<String> {
        let Some((frame, r)) = &self.last else {
            return vec!["no frame yet".into()];
        };
        r.events
            .iter()
            .map(|e| {
                describe(&EventLine {
                    frame: frame.index,
                    event: e.clone(),
                })
            })
            .collect()
    }

    /// Runs one command line; false when the session should end.
    fn command(&mut self, line: &str, out: &mut impl Write) -> anyhow::Result<bool> {
        let words: Vec<&str> = line.split_whitespace().collect();
        let number = |k: usize| words.get(k).and_then(|w| w.parse::<u64>().ok());
        match words.as_slice() {
            [] => {}
            ["q" | "quit" | "exit"] => return Ok(false),
            ["h" | "help"] => writeln!(out, "{HELP}")?,
            ["n" | "next"] | ["n" | "next", _] => {
                let count = if words.len() == 1 { Some(1) } else { number(1) };
                let Some(count) = count else {
                    writeln!(out, "n takes a number of frames, e.g. n 10")?;
                    return Ok(true);
                };
                for _ in 0..count {
                    if !self.next()? {
                        writeln!(out, "end of the bag")?;
                        break;
                    }
                }
                writeln!(out, "{}", self.summary())?;
            }
            ["goto", _] => match number(1) {
                Some(target) => {
                    let at = self.last.as_ref().map(|(f, _)| f.index);
                    if at.is_some_and(|i| i >= target) {
                        writeln!(
                            out,
                            "already at frame {} (frames only go forward; restart to go back)",
                            at.unwrap_or(0)
                        )?;
                    } else {
                        while self.last.as_ref().is_none_or(|(f, _)| f.index < target) {
                            if !self.next()? {
                                writeln!(out, "end of the bag before frame {target}")?;
                                break;
                            }
                        }
                        writeln!(out, "{}", self.summary())?;
                    }
                }
                None => writeln!(out, "goto takes a frame index, e.g. goto 120")?,
            },
            ["show"] => writeln!(out, "{}", self.summary())?,
            ["show", "vertex", _] => match number(2) {
                Some(id) => writeln!(out, "{}", self.vertex(id))?,
                None => writeln!(out, "show vertex takes a vertex id")?,
            },
            ["events"] => {
                for e in self.events() {
                    writeln!(out, "{e}")?;
                }
            }
            ["save", dir] => {
                let Some((frame, _)) = &self.last else {
                    writeln!(out, "no frame to save yet")?;
                    return Ok(true);
                };
                write_checkpoint(Path::new(dir), frame.index, &self.planner)?;
                writeln!(
                    out,
                    "saved the state after frame {} to {dir} (replay --resume-from {dir})",
                    frame.index
                )?;
            }
            _ => writeln!(out, "unknown command `{line}`; {HELP}")?,
        }
        Ok(true)
    }
}

pub fn run(args: StepArgs) -> anyhow::Result<()> {
    let config = load_config(args.frames.config.as_deref())?;
    let bag = Bag::open(&args.frames.bag)?;
    let frames = Frames::new(&bag, args.frames.options())?;
    let mut planner = Planner::new(config);
    planner.threads = args.frames.thread_count();
    let mut session = Session {
        frames,
        planner,
        last: None,
    };
    let interactive = std::io::stdin().is_terminal();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if interactive {
        writeln!(out, "{} — {HELP}", args.frames.bag.display())?;
    }
    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    loop {
        if interactive {
            write!(out, "airfar> ")?;
            out.flush()?;
        }
        let Some(line) = lines.next() else { break };
        let line = line.map_err(|e| BadInput(format!("stdin: {e}")))?;
        if !session.command(line.trim(), &mut out)? {
            break;
        }
        out.flush()?;
    }
    Ok(())
}
