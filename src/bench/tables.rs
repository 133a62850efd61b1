//! `report.md`: the bench run's numbers laid out as the paper's tables, the paper's own figures
//! in the columns beside ours, then the targets and every query.

use super::paper::{self, SearchTables};
use super::peers::PeerResult;
use super::queries::QueryResult;
use super::report::{Report, SceneReport};
use super::targets::{a_star_speedup, peer, peer_speedup};
use std::fmt::Write;

/// OMPL's class names and the paper's names for them.
const PEERS: [(&str, &str); 2] = [("RRTstar", "RRT*"), ("BITstar", "BIT*")];

pub fn markdown(report: &Report) -> String {
    let mut md = String::new();
    header(&mut md, report);
    targets(&mut md, report);
    update_table(&mut md, report);
    for scene in report.scenes.iter().filter(|s| !s.queries.is_empty()) {
        search_tables(&mut md, report, scene);
    }
    system_table(&mut md, report);
    for scene in report.scenes.iter().filter(|s| !s.queries.is_empty()) {
        query_table(&mut md, scene);
    }
    md
}

fn header(md: &mut String, r: &Report) {
    let m = &r.machine;
    let s = &r.settings;
    let _ = writeln!(md, "# airfar bench, {}\n", r.date);
    let _ = writeln!(
        md,
        "Measured on {} ({} cores, {:.0} GiB, {}), airfar {}, the planner on {} thread. \
         The paper's figures are from {}.\n",
        m.cpu,
        m.cores,
        m.memory_gib,
        m.os,
        r.airfar_version,
        s.threads,
        paper::MACHINE
    );
    let ompl: Vec<&str> = r
        .scenes
        .iter()
        .filter_map(|s| s.ompl_version.as_deref())
        .collect();
    let peers = match (s.peers.is_empty(), s.peer_budget_s, ompl.first()) {
        (false, Some(budget), Some(version)) => format!(
            "OMPL {version} ({}) with {budget} s per run",
            s.peers
                .iter()
                .map(|p| peer_name(p))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        _ => "none (run with `--peers ompl` to include RRT* and BIT*)".into(),
    };
    let _ = writeln!(
        md,
        "Queries: {} seeded start/goal pairs a scene (seed {}) plus the longest flight the route \
         allows; our times are the median of {} runs. Peers: {peers}.\n",
        s.queries, s.seed, s.repeat
    );
    let _ = writeln!(
        md,
        "Path quality is ground-truth length / our length. The ground truth is the voxel A* of \
         `src/baseline` (26-connected, Lazy Theta*, tightened) over the simulated world's surfaces, \
         grown by the drone's radius; RRT* and BIT* search the same grid with the same rule \
         (a state is valid in a free voxel, a motion is checked every half voxel). Times leave \
         out building the map: our graph, the A*'s grid. The peers' times include a Python \
         callback for every validity check.\n"
    );
}

fn peer_name(ompl_name: &str) -> &str {
    PEERS
        .iter()
        .find(|(ompl, _)| *ompl == ompl_name)
        .map_or(ompl_name, |(_, paper)| paper)
}

fn targets(md: &mut String, r: &Report) {
    let _ = writeln!(md, "## Targets\n");
    let _ = writeln!(md, "| scene | what | target | measured | |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    for t in &r.targets {
        let verdict = if t.met { "met" } else { "**short**" };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {verdict} |",
            t.scene, t.what, t.target, t.measured
        );
    }
    md.push('\n');
}

fn update_table(md: &mut String, r: &Report) {
    let _ = writeln!(md, "## 3D V-graph update time, ms a frame\n");
    let _ = writeln!(
        md,
        "Layers, local graph and merge, over each scene's mapping flight. The paper gives a mean.\n"
    );
    let _ = writeln!(
        md,
        "| scene | sensor | frames | vertices | edges | p50 | p90 | max | mean | paper: Air-FAR | paper: FAR |"
    );
    let _ = writeln!(md, "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|");
    for s in &r.scenes {
        let (ours, far) = paper::scene_of(&s.scene).map_or(("-".into(), "-".into()), |p| {
            (
                format!("{:.1}", p.update_ms),
                format!("{:.1}", p.far_update_ms),
            )
        });
        let u = &s.update;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {ours} | {far} |",
            s.scene,
            s.sensor,
            s.frames,
            s.vertices,
            s.edges,
            ms(u.p50),
            ms(u.p90),
            ms(u.max),
            ms(u.mean)
        );
    }
    md.push('\n');
}

/// A time in ms as the tables print it.
fn ms(v: f64) -> String {
    if !v.is_finite() {
        "-".into()
    } else if v < 10.0 {
        format!("{v:.2}")
    } else if v < 1000.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.0}")
    }
}

/// A time that may not have happened within `budget_s`.
fn ms_within(v: Option<f64>, budget_s: f64) -> String {
    v.map_or_else(|| format!("> {}", ms(budget_s * 1e3)), ms)
}

fn pct(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.1}"))
}

/// The median of times where a missing one (out of budget) counts as the longest.
fn median_within(values: &[Option<f64>], budget_s: f64) -> String {
    let mut sorted: Vec<f64> = values.iter().map(|v| v.unwrap_or(f64::INFINITY)).collect();
    sorted.sort_by(f64::total_cmp);
    match sorted.get(sorted.len().saturating_sub(1) / 2) {
        None => "-".into(),
        Some(v) if v.is_finite() => ms(*v),
        Some(_) => format!("> {}", ms(budget_s * 1e3)),
    }
}

fn min_of(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    values.flatten().reduce(f64::min)
}

fn median_of(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let v: Vec<f64> = values.flatten().collect();
    (!v.is_empty()).then(|| super::percentile(&v, 0.5))
}

/// The paper's two cells for `method`, or dashes.
fn paper_cells(rows: Option<&[paper::Row]>, method: &str) -> (String, String) {
    rows.and_then(|rows| paper::row(rows, method))
        .map_or(("-".into(), "-".into()), |r| (r.1.into(), r.2.into()))
}

fn search_tables(md: &mut String, r: &Report, scene: &SceneReport) {
    let tables: Option<&SearchTables> =
        paper::scene_of(&scene.scene).and_then(|p| p.search.as_ref());
    let budget = r.settings.peer_budget_s.unwrap_or(0.0);
    let queries: Vec<&QueryResult> = scene.queries.iter().filter(|q| q.gt.is_some()).collect();
    let longest = scene.longest();
    let title = match longest {
        Some(q) => match &q.gt {
            Some(t) => format!(
                "longest query {:.0} m (straight {:.0} m)",
                t.len_m, q.straight_m
            ),
            None => format!(
                "longest query {:.0} m straight, with no ground truth",
                q.straight_m
            ),
        },
        None => "no long query".into(),
    };
    let paper_len = tables.map_or(String::new(), |t| {
        format!("; the paper's path: {:.0} m", t.path_m)
    });
    let _ = writeln!(
        md,
        "## {}: search time, ms ({title}; {} queries{paper_len})\n",
        scene.scene,
        queries.len()
    );
    let _ = writeln!(
        md,
        "Initial: our vertex-domain path, a peer's first solution. Refined: ours after \
         refinement, a peer's time to 1.05 × ground truth. Medians and maxima are over the {} \
         queries with a ground truth (the peers run on those only); \"> {}\": not within the \
         peer's budget.\n",
        queries.len(),
        ms(budget * 1e3)
    );
    let _ = writeln!(
        md,
        "| method | longest: initial | longest: refined | median: initial | median: refined | max: refined | paper: initial | paper: refined |"
    );
    let _ = writeln!(md, "|---|--:|--:|--:|--:|--:|--:|--:|");
    let paper_time = tables.map(|t| &t.time_ms[..]);
    let gt_search = |q: &QueryResult| q.gt.as_ref().map(|t| t.search_ms);
    let (pi, pr) = paper_cells(paper_time, "A*");
    let _ = writeln!(
        md,
        "| voxel A* (src/baseline) | {} | - | {} | - | - | {pi} | {pr} |",
        longest.and_then(gt_search).map_or("-".into(), ms),
        median_of(queries.iter().map(|q| gt_search(q))).map_or("-".into(), ms),
    );
    for (ompl, name) in PEERS {
        // Only the queries the peer ran on: those with a ground truth to aim at.
        let runs: Vec<&PeerResult> = queries.iter().filter_map(|q| peer(q, ompl)).collect();
        if runs.is_empty() {
            continue;
        }
        let firsts: Vec<Option<f64>> = runs.iter().map(|p| p.first_ms).collect();
        let nears: Vec<Option<f64>> = runs.iter().map(|p| p.near_ms).collect();
        let worst = if nears.iter().any(Option::is_none) {
            format!("> {}", ms(budget * 1e3))
        } else {
            ms(nears.iter().flatten().copied().fold(0.0, f64::max))
        };
        let on_longest = longest.and_then(|q| peer(q, ompl));
        let (pi, pr) = paper_cells(paper_time, name);
        let _ = writeln!(
            md,
            "| {name} (OMPL) | {} | {} | {} | {} | {worst} | {pi} | {pr} |",
            on_longest.map_or("-".into(), |p| ms_within(p.first_ms, budget)),
            on_longest.map_or("-".into(), |p| ms_within(p.near_ms, budget)),
            median_within(&firsts, budget),
            median_within(&nears, budget),
        );
    }
    let (pi, pr) = paper_cells(paper_time, "Ours");
    let _ = writeln!(
        md,
        "| ours | {} | {} | {} | {} | {} | {pi} | {pr} |",
        longest.map_or("-".into(), |q| ms(q.initial_ms)),
        longest.map_or("-".into(), |q| ms(q.refined_ms)),
        median_of(queries.iter().map(|q| Some(q.initial_ms))).map_or("-".into(), ms),
        median_of(queries.iter().map(|q| Some(q.refined_ms))).map_or("-".into(), ms),
        ms(queries.iter().map(|q| q.refined_ms).fold(0.0, f64::max)),
    );
    md.push('\n');
    quality_table(md, scene, tables);
}

fn quality_table(md: &mut String, scene: &SceneReport, tables: Option<&SearchTables>) {
    let queries = &scene.queries;
    let longest = scene.longest();
    let _ = writeln!(
        md,
        "## {}: path quality, % (ground truth / length; ground truth at {:.2} m voxels)\n",
        scene.scene, scene.gt_voxel_m
    );
    let _ = writeln!(
        md,
        "| method | longest: initial | longest: refined | min: initial | min: refined | median: refined | paper: initial | paper: refined |"
    );
    let _ = writeln!(md, "|---|--:|--:|--:|--:|--:|--:|--:|");
    let paper_quality = tables.map(|t| &t.quality_pct[..]);
    let mut row = |name: &str,
                   paper_name: &str,
                   initial: &dyn Fn(&QueryResult) -> Option<f64>,
                   refined: &dyn Fn(&QueryResult) -> Option<f64>| {
        let (pi, pr) = paper_cells(paper_quality, paper_name);
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} | {} | {} | {pi} | {pr} |",
            pct(longest.and_then(initial)),
            pct(longest.and_then(refined)),
            pct(min_of(queries.iter().map(initial))),
            pct(min_of(queries.iter().map(refined))),
            pct(median_of(queries.iter().map(refined))),
        );
    };
    let truth = |q: &QueryResult| q.gt.as_ref().map(|_| 100.0);
    row("voxel A* (the ground truth)", "A*", &truth, &truth);
    for (ompl, name) in PEERS {
        if !queries.iter().any(|q| peer(q, ompl).is_some()) {
            continue;
        }
        let first = |q: &QueryResult| q.quality(peer(q, ompl)?.first_m);
        let best = |q: &QueryResult| q.quality(peer(q, ompl)?.best_m);
        row(&format!("{name} (OMPL)"), name, &first, &best);
    }
    let initial = |q: &QueryResult| q.quality(q.initial_m);
    let refined = |q: &QueryResult| q.quality(q.refined_m);
    row("ours", "Ours", &initial, &refined);
    // Against the voxel search over the clouds the flight saw, as `airfar plan` reports.
    let cloud = |ours: fn(&QueryResult) -> Option<f64>| {
        move |q: &QueryResult| Some(100.0 * q.cloud_gt.as_ref()?.len_m / ours(q)?)
    };
    row(
        "ours, against the voxel A* over the mapped clouds",
        "-",
        &cloud(|q| q.initial_m),
        &cloud(|q| q.refined_m),
    );
    md.push('\n');
}

fn system_table(md: &mut String, r: &Report) {
    let _ = writeln!(md, "## System level: travel distance and time\n");
    let paper_cell = |scene: &str, method: &str| {
        if scene.starts_with("deadend") {
            return match method {
                "Ours" => paper::REAL_WORLD_DEADEND.to_string(),
                _ => "-".into(),
            };
        }
        paper::scene_of(scene)
            .and_then(|p| p.search.as_ref())
            .and_then(|t| paper::row(&t.travel, method))
            .map_or("-".to_string(), |r| format!("{} m / {} s", r.1, r.2))
    };
    let flown: Vec<&SceneReport> = r.scenes.iter().filter(|s| !s.flights.is_empty()).collect();
    if flown.is_empty() {
        let _ = writeln!(
            md,
            "No closed-loop flights in this run (it was asked for with `--no-flights`). The paper's:\n"
        );
        let _ = writeln!(md, "| method | garage | factory |");
        let _ = writeln!(md, "|---|--:|--:|");
        for method in ["A*", "FAR", "Ours"] {
            let _ = writeln!(
                md,
                "| {method} | {} | {} |",
                paper_cell("garage", method),
                paper_cell("factory", method)
            );
        }
        md.push('\n');
        return;
    }
    let _ = writeln!(
        md,
        "Each scene flown closed loop (`airfar fly`) from where its mapping flight starts to where \
         it ends, with no map at the start: at most {} m/s and {} m/s², the goal reached within {} m. \
         The A* system plans on the voxels seen so far (unknown space free, except unseen space near \
         the drone above or below its sensor's view) under a ceiling one slab above start and goal. The \
         simulated clock does not wait for a planner: the planning times are wall time per frame, \
         beside. The paper's routes are its own (the garage's 530 m, the factory's 974 m); its \
         dead-end figures are from its real-world flight.\n",
        crate::sim::closed_loop::DEFAULT_SPEED,
        crate::sim::closed_loop::DEFAULT_ACCEL,
        crate::sim::closed_loop::DEFAULT_GOAL_TOLERANCE_M,
    );
    let _ = writeln!(
        md,
        "| scene | pilot | ending | travel | time | straight line | planning p50 / max | paper |"
    );
    let _ = writeln!(md, "|---|---|---|--:|--:|--:|--:|--:|");
    for scene in &flown {
        for f in &scene.flights {
            let method = if f.pilot == "astar" { "A*" } else { "Ours" };
            let ending = match &f.reason {
                Some(why) => format!("{}: {why}", f.ending.replace('_', " ")),
                None => f.ending.clone(),
            };
            let _ = writeln!(
                md,
                "| {} | [{}]({}/flight.png) | {ending} | {:.1} m | {:.1} s | {:.1} m | {} / {} ms | {} |",
                scene.scene,
                if f.pilot == "astar" { "voxel A*" } else { "Air-FAR" },
                f.dir,
                f.travel_m,
                f.time_s,
                f.straight_m,
                ms(f.plan_p50_ms),
                ms(f.plan_max_ms),
                paper_cell(&scene.scene, method)
            );
        }
    }
    md.push('\n');
    for scene in &flown {
        let by = |pilot: &str| {
            scene
                .flights
                .iter()
                .find(|f| f.pilot == pilot && f.reached())
        };
        if let (Some(ours), Some(astar)) = (by("airfar"), by("astar")) {
            let _ = writeln!(
                md,
                "- {}: the voxel A* flew {:.2}× Air-FAR's distance and took {:.2}× its time.",
                scene.scene,
                astar.travel_m / ours.travel_m,
                astar.time_s / ours.time_s
            );
        }
    }
    let _ = writeln!(
        md,
        "- The paper's A* system flew 1.33× its distance and took 1.71× its time in the garage, \
         1.32× and 1.41× in the factory.\n"
    );
}

fn query_table(md: &mut String, scene: &SceneReport) {
    let _ = writeln!(md, "## {}: every query\n", scene.scene);
    let has_peers = scene.queries.iter().any(|q| !q.peers.is_empty());
    let mut head = String::from(
        "| # | straight, m | outcome | ours: initial, m | ours: refined, m | ground truth, m | quality, % | initial, ms | refined, ms | A*, ms |",
    );
    let mut rule = String::from("|--:|--:|---|--:|--:|--:|--:|--:|--:|--:|");
    if has_peers {
        for (_, name) in PEERS {
            let _ = write!(head, " {name}: first / 1.05×, ms |");
            rule.push_str("--:|");
        }
        head.push_str(" vs BIT* | vs A* |");
        rule.push_str("--:|--:|");
    } else {
        head.push_str(" vs A* |");
        rule.push_str("--:|");
    }
    let _ = writeln!(md, "{head}\n{rule}");
    let m = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.1}"));
    for q in &scene.queries {
        let outcome = serde_json::to_value(q.outcome)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let _ = write!(
            md,
            "| {}{} | {:.1} | {outcome} | {} | {} | {} | {} | {} | {} | {} |",
            q.index,
            if q.longest { " (longest)" } else { "" },
            q.straight_m,
            m(q.initial_m),
            m(q.refined_m),
            q.gt.as_ref().map_or_else(
                || format!(
                    "none: {}",
                    q.gt_missing.as_deref().unwrap_or("not searched")
                ),
                |t| format!("{:.1}", t.len_m)
            ),
            pct(q.quality(q.refined_m)),
            ms(q.initial_ms),
            ms(q.refined_ms),
            q.gt.as_ref().map_or("-".into(), |t| ms(t.search_ms)),
        );
        let ratio = |r: Option<super::targets::Ratio>| r.map_or("-".into(), |r| r.to_string());
        if has_peers {
            for (ompl, _) in PEERS {
                let cell = peer(q, ompl).map_or("-".into(), |p| {
                    format!(
                        "{} / {}",
                        ms_within(p.first_ms, p.budget_s),
                        if p.first_ms.is_some() {
                            ms_within(p.near_ms, p.budget_s)
                        } else {
                            "-".into()
                        }
                    )
                });
                let _ = write!(md, " {cell} |");
            }
            let _ = write!(md, " {} |", ratio(peer_speedup(q, "BITstar")));
        }
        let _ = writeln!(md, " {} |", ratio(a_star_speedup(q)));
    }
    md.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_out_of_budget_count_as_longest() {
        assert_eq!(median_within(&[Some(3.0), None, Some(1.0)], 5.0), "3.00");
        assert_eq!(median_within(&[None, None, Some(1.0)], 5.0), "> 5000");
        assert_eq!(median_within(&[], 5.0), "-");
        assert_eq!(ms(1234.5), "1234");
        assert_eq!(ms(12.34), "12.3");
    }
}
