//! `airfar replay`: a bag through the planner into a run directory, with a progress bar.

use super::input::{frame_spinner, load_config, parse_point, BadInput};
use airfar::replay::{replay, CloudFrame, FrameOptions, PoseAt, ReplayError, ReplayOptions};
use clap::{Args, ValueEnum};
use nalgebra::Point3;
use std::path::PathBuf;

/// Where the clouds' points are.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum CloudFrameArg {
    /// Already in the map frame (a registered scan).
    Map,
    /// In the body frame; brought into the map with the odometry pose.
    Body,
    /// In the frame its header names; brought into the map with the bag's TF at its stamp.
    Tf,
}

/// Which frame the clouds are in, shared by `replay`, `step` and `plan`.
#[derive(Debug, Args)]
pub struct CloudFrameArgs {
    #[arg(long, value_enum, default_value = "map")]
    pub cloud_frame: CloudFrameArg,
    /// A TF topic for `--cloud-frame tf` (repeat for more); one named `..._static` is timeless.
    #[arg(long = "tf-topic", value_name = "TOPIC", default_values = ["/tf", "/tf_static"])]
    pub tf_topics: Vec<String>,
}

impl CloudFrameArgs {
    /// `options` with these clouds' frame and TF topics.
    pub fn apply(&self, options: FrameOptions) -> FrameOptions {
        FrameOptions {
            cloud_frame: match self.cloud_frame {
                CloudFrameArg::Map => CloudFrame::Map,
                CloudFrameArg::Body => CloudFrame::Body,
                CloudFrameArg::Tf => CloudFrame::Tf,
            },
            tf_topics: self.tf_topics.clone(),
            ..options
        }
    }
}

/// The options that pick and assemble frames, shared by `replay` and `step`.
#[derive(Debug, Args)]
pub struct FrameArgs {
    /// A rosbag2 directory or a bare .mcap file.
    pub bag: PathBuf,
    /// Planner config (YAML; any key of the defaults).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Skip clouds stamped earlier than this after the bag starts, s.
    #[arg(long, value_name = "SEC")]
    pub start_offset: Option<f64>,
    /// Stop after clouds stamped this long after the bag starts, s.
    #[arg(long, value_name = "SEC")]
    pub until: Option<f64>,
    /// Only frames A to B-1, e.g. 10..50.
    #[arg(long, value_name = "A..B", value_parser = parse_range)]
    pub frames: Option<(u64, u64)>,
    #[arg(long, default_value = "/registered_scan")]
    pub cloud_topic: String,
    #[arg(long, default_value = "/state_estimation")]
    pub odom_topic: String,
    #[arg(long, default_value = "/goal_point")]
    pub goal_topic: String,
    /// Use this goal for every frame instead of the bag's, x,y,z.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub goal: Option<[f64; 3]>,
    #[command(flatten)]
    pub cloud: CloudFrameArgs,
    /// Take the last odometry (and TF) before a cloud instead of interpolating.
    #[arg(long)]
    pub pose_last_before: bool,
    /// Threads the planner works on (default: one a core, at most 8); the result is the same
    /// for any count.
    #[arg(long)]
    pub threads: Option<usize>,
}

impl FrameArgs {
    /// The thread count asked for, or one a core.
    pub fn thread_count(&self) -> usize {
        self.threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get().min(8)))
            .max(1)
    }

    pub fn options(&self) -> FrameOptions {
        self.cloud.apply(FrameOptions {
            cloud_topic: self.cloud_topic.clone(),
            odom_topic: self.odom_topic.clone(),
            goal_topic: self.goal_topic.clone(),
            goal: self.goal.map(Point3::from),
            pose_at: if self.pose_last_before {
                PoseAt::LastBefore
            } else {
                PoseAt::Interpolate
            },
            ..FrameOptions::default()
        })
    }
}

fn parse_range(text: &str) -> Result<(u64, u64), String> {
    let bad = || format!("`{text}` is not a frame range (expected A..B, e.g. 10..50)");
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let (a, b) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if a >= b {
        return Err(bad());
    }
    Ok((a, b))
}

#[derive(Debug, Args)]
pub struct ReplayArgs {
    #[command(flatten)]
    frames: FrameArgs,
    /// The run directory to write.
    #[arg(short = 'o', long = "out")]
    out: PathBuf,
    /// A snapshot and checkpoint every K frames (and always at the last).
    #[arg(long, value_name = "K")]
    snapshot_every: Option<u64>,
    /// Continue from a checkpoint of an earlier run: RUN_DIR/checkpoints/FRAME.
    #[arg(long, value_name = "DIR")]
    resume_from: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

pub fn run(args: ReplayArgs) -> anyhow::Result<()> {
    let config = load_config(args.frames.config.as_deref())?;
    let options = ReplayOptions {
        frames: args.frames.options(),
        start_offset_s: args.frames.start_offset,
        until_s: args.frames.until,
        frame_range: args.frames.frames,
        snapshot_every: args.snapshot_every,
        snapshot_frames: Default::default(),
        threads: args.frames.thread_count(),
        resume_from: args.resume_from.clone(),
    };
    let bar = frame_spinner(args.quiet);
    let summary = replay(&args.frames.bag, &args.out, config, &options, |f| {
        bar.set_position(f.index);
        bar.set_message(format!("{} vertices, {} edges", f.vertices, f.edges));
    })
    .map_err(|e| match e {
        ReplayError::Input(m) => anyhow::Error::new(BadInput(m)),
        ReplayError::Bag(b) => anyhow::Error::new(b),
        other => anyhow::Error::new(other),
    })?;
    bar.finish_and_clear();
    let skipped: u64 = summary.skipped.values().sum();
    let mut text = format!(
        "replayed {} frames of {} ({} skipped",
        summary.frames,
        args.frames.bag.display(),
        skipped
    );
    for (reason, n) in &summary.skipped {
        text.push_str(&format!("; {n} {reason}"));
    }
    text.push_str(").");
    if let Some(last) = &summary.last {
        text.push_str(&format!(
            " Last frame {}: {} vertices, {} edges, fingerprint {}",
            last.index, last.vertices, last.edges, last.fingerprint
        ));
        match last.outcome {
            Some(o) if last.path_len_m > 0.0 => text.push_str(&format!(
                ", path {:.2} m ({:.2} m before refinement, {})",
                last.path_len_m,
                last.path_len_initial_m,
                serde_json::to_string(&o)
                    .unwrap_or_default()
                    .trim_matches('"')
            )),
            Some(o) => text.push_str(&format!(
                ", no path ({})",
                serde_json::to_string(&o)
                    .unwrap_or_default()
                    .trim_matches('"')
            )),
            None => text.push_str(", no goal"),
        }
        text.push('.');
    }
    let d = summary.run_dir.display();
    text.push_str(&format!(
        " Results in {d}: run.json (per-frame fingerprints and paths), events.jsonl (every graph \
         change and why), snapshots/, checkpoints/, and outputs.mcap (open it in Foxglove)."
    ));
    if summary.frames == 0 {
        return Err(BadInput(format!(
            "{}: no frame could be replayed from {} ({text})",
            args.frames.bag.display(),
            args.frames.cloud_topic
        ))
        .into());
    }
    println!("{text}");
    Ok(())
}
