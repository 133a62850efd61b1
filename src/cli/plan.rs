//! `airfar plan`: replay a bag up to a frame, plan to a goal on what the planner then knows,
//! and put the voxel ground truth (Lazy Theta*, tightened) beside it.

use super::input::{load_config, parse_point, BadInput};
use super::replay::CloudFrameArgs;
use airfar::bag::Bag;
use airfar::baseline::{self, Occupancy};
use airfar::planner::search::{Outcome, SearchResult};
use airfar::planner::Planner;
use airfar::replay::{FrameOptions, Frames};
use clap::Args;
use nalgebra::Point3;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// A rosbag2 directory or a bare .mcap file.
    bag: PathBuf,
    /// The goal, x,y,z in metres in the map frame.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    goal: [f64; 3],
    /// Replay up to and including this frame (default: the last).
    #[arg(long)]
    frame: Option<u64>,
    /// Planner config (YAML; any key of the defaults).
    #[arg(long)]
    config: Option<PathBuf>,
    #[arg(long, default_value = "/registered_scan")]
    cloud_topic: String,
    #[arg(long, default_value = "/state_estimation")]
    odom_topic: String,
    #[command(flatten)]
    cloud: CloudFrameArgs,
    /// One JSON object instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: PlanArgs) -> anyhow::Result<()> {
    let config = load_config(args.config.as_deref())?;
    let bag = Bag::open(&args.bag)?;
    let options = args.cloud.apply(FrameOptions {
        cloud_topic: args.cloud_topic.clone(),
        odom_topic: args.odom_topic.clone(),
        ..FrameOptions::default()
    });
    let mut frames = Frames::new(&bag, options)?;
    let mut planner = Planner::new(config.clone());
    let mut last = None;
    for frame in frames.by_ref() {
        let frame = frame?;
        let (index, robot) = (frame.index, frame.robot);
        // The goal is the user's; what the bag asked for does not steer this replay.
        let frame = airfar::planner::Frame {
            goal: None,
            ..frame
        };
        planner.step(&frame);
        last = Some((index, robot));
        if args.frame.is_some_and(|n| index >= n) {
            break;
        }
    }
    let Some((index, robot)) = last else {
        let skipped: Vec<String> = frames
            .skipped
            .iter()
            .map(|(r, n)| format!("{n} × {r}"))
            .collect();
        return Err(BadInput(format!(
            "{}: no frame could be assembled from {} ({})",
            args.bag.display(),
            args.cloud_topic,
            if skipped.is_empty() {
                "no clouds".into()
            } else {
                skipped.join(", ")
            }
        ))
        .into());
    };
    if let Some(n) = args.frame.filter(|&n| n > index) {
        return Err(BadInput(format!(
            "{}: --frame {n}: the bag has frames 0 to {index}",
            args.bag.display()
        ))
        .into());
    }
    let goal = Point3::from(args.goal);
    // Refinement is not part of the visibility index, so the clone keeps using it.
    let mut initial_only = planner.clone();
    initial_only.config.refine_iterations = 0;
    let clock = Instant::now();
    initial_only.plan(robot, goal);
    let initial_ms = clock.elapsed().as_secs_f64() * 1e3;
    let clock = Instant::now();
    let result = planner
        .plan(robot, goal)
        .unwrap_or_else(|| unreachable!("a frame was stepped"));
    let refined_ms = clock.elapsed().as_secs_f64() * 1e3;
    let gt = ground_truth(&planner, robot, goal);
    if args.json {
        let xyz = |p: &Vec<Point3<f64>>| p.iter().map(|q| [q.x, q.y, q.z]).collect::<Vec<_>>();
        let v = json!({
            "frame": index,
            "start": [robot.x, robot.y, robot.z],
            "goal": args.goal,
            "inflation_m": config.robot_radius,
            "outcome": result.outcome,
            "path_initial": xyz(&result.initial),
            "path": xyz(&result.refined),
            "len_initial_m": result.initial_len,
            "len_m": result.refined_len,
            "gt_len_m": gt.as_ref().ok().map(|g| g.length),
            "search_initial_ms": initial_ms,
            "search_refined_ms": refined_ms,
            "vertices": planner.graph.vertices.len(),
            "edges": planner.graph.edges.len(),
        });
        println!("{v}");
    } else {
        print!(
            "{}",
            text_report(index, robot, goal, &result, initial_ms, refined_ms, &gt, &planner)
        );
    }
    Ok(())
}

/// The voxel ground truth over the planner's own remembered obstacles, inflated the same way,
/// in the planner's flight envelope: from the ground clearance up to where its layers reach.
fn ground_truth(
    planner: &Planner,
    robot: Point3<f64>,
    goal: Point3<f64>,
) -> Result<baseline::GroundTruth, String> {
    let c = &planner.config;
    let lo = Point3::new(
        robot.x.min(goal.x) - c.window_size / 2.0,
        robot.y.min(goal.y) - c.window_size / 2.0,
        c.ground_z + c.ground_clearance,
    );
    let hi = Point3::new(
        robot.x.max(goal.x) + c.window_size / 2.0,
        robot.y.max(goal.y) + c.window_size / 2.0,
        robot.z.max(goal.z) + c.window_above,
    );
    let points = planner
        .map
        .points_in([lo.x, lo.y, f64::NEG_INFINITY], [hi.x, hi.y, f64::INFINITY]);
    let grid = Occupancy::from_points(
        &points,
        lo,
        hi,
        c.resolution,
        c.robot_radius,
        c.slab_thickness / 2.0,
    )
    .ok_or("the ground-truth grid would be too large")?;
    baseline::plan(&grid, &robot, &goal).ok_or_else(|| "no voxel path".to_string())
}

#[allow(clippy::too_many_arguments)]
fn text_report(
    index: u64,
    robot: Point3<f64>,
    goal: Point3<f64>,
    r: &SearchResult,
    initial_ms: f64,
    refined_ms: f64,
    gt: &Result<baseline::GroundTruth, String>,
    planner: &Planner,
) -> String {
    let p = |q: &Point3<f64>| format!("({:.2}, {:.2}, {:.2})", q.x, q.y, q.z);
    let mut s = format!(
        "after frame {index}: {} vertices, {} edges; robot {} → goal {}\n",
        planner.graph.vertices.len(),
        planner.graph.edges.len(),
        p(&robot),
        p(&goal)
    );
    if r.outcome != Outcome::Found {
        s.push_str(&format!(
            "no path: {}\n",
            serde_json::to_string(&r.outcome)
                .unwrap_or_default()
                .trim_matches('"')
        ));
        return s;
    }
    s.push_str(&format!(
        "initial path: {} waypoints, {:.2} m, {initial_ms:.2} ms\n",
        r.initial.len(),
        r.initial_len
    ));
    s.push_str(&format!(
        "refined path: {} waypoints, {:.2} m, {refined_ms:.2} ms (initial + refinement)\n",
        r.refined.len(),
        r.refined_len
    ));
    match gt {
        Ok(g) => s.push_str(&format!(
            "ground truth (voxel Lazy Theta*): {:.2} m, quality {:.1} %\n",
            g.length,
            100.0 * g.length / r.refined_len
        )),
        Err(e) => s.push_str(&format!("ground truth: none ({e})\n")),
    }
    for q in &r.refined {
        s.push_str(&format!("  {}\n", p(q)));
    }
    s
}
