//! The targets of issue #9 checked against one scene's numbers: met, or short and by how much.

use super::peers::PeerResult;
use super::queries::QueryResult;
use super::report::SceneReport;
use serde::{Deserialize, Serialize};

/// The lowest path quality (ground truth / ours) every query must reach, %.
pub const QUALITY_PCT: f64 = 98.5;
/// How many times faster than BIT* reaching 1.05 × ground truth our refined search must be.
pub const BIT_SPEEDUP: f64 = 50.0;
/// How many times faster than the voxel A* our refined search must be.
pub const A_STAR_SPEEDUP: f64 = 100.0;

/// One target for one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetCheck {
    pub scene: String,
    pub what: String,
    pub target: String,
    pub measured: String,
    pub met: bool,
}

/// How many times faster we were; `at_least` when the peer ran out of budget first, so the
/// true ratio is larger.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ratio {
    pub value: f64,
    pub at_least: bool,
}

impl std::fmt::Display for Ratio {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sign = if self.at_least { "≥ " } else { "" };
        if self.value >= 100.0 {
            write!(f, "{sign}{:.0}×", self.value)
        } else {
            write!(f, "{sign}{:.1}×", self.value)
        }
    }
}

/// `planner`'s run on query `q` (as OMPL names it: `RRTstar`, `BITstar`).
pub fn peer<'a>(q: &'a QueryResult, planner: &str) -> Option<&'a PeerResult> {
    q.peers.iter().find(|p| p.planner == planner)
}

/// Our refined search against `planner` reaching 1.05 × the ground truth.
pub fn peer_speedup(q: &QueryResult, planner: &str) -> Option<Ratio> {
    q.refined_m?;
    let p = peer(q, planner)?;
    Some(match p.near_ms {
        Some(ms) => Ratio {
            value: ms / q.refined_ms,
            at_least: false,
        },
        None => Ratio {
            value: p.budget_s * 1e3 / q.refined_ms,
            at_least: true,
        },
    })
}

/// Our refined search against the voxel A*'s search (its grid's construction left out, as
/// ours leaves out the graph's).
pub fn a_star_speedup(q: &QueryResult) -> Option<Ratio> {
    q.refined_m?;
    Some(Ratio {
        value: q.gt.as_ref()?.search_ms / q.refined_ms,
        at_least: false,
    })
}

/// The per-frame update and refined-search limits for a scene, ms: the factory's are the
/// looser ones; refined search has targets in the garage and the factory only.
fn limits(scene: &str) -> (f64, Option<f64>) {
    if scene.starts_with("factory") {
        (40.0, Some(15.0))
    } else if scene.starts_with("garage") {
        (20.0, Some(5.0))
    } else {
        (20.0, None)
    }
}

pub fn check(scene: &SceneReport) -> Vec<TargetCheck> {
    let name = &scene.scene;
    let at = |what: &str, target: String, measured: String, met: bool| TargetCheck {
        scene: name.clone(),
        what: what.to_string(),
        target,
        measured,
        met,
    };
    let (update_limit, search_limit) = limits(name);
    let mut checks = vec![at(
        "graph update p50",
        format!("≤ {update_limit:.0} ms"),
        format!(
            "{:.1} ms (p90 {:.1}, max {:.1})",
            scene.update.p50, scene.update.p90, scene.update.max
        ),
        scene.update.p50 <= update_limit,
    )];
    let planned: Vec<&QueryResult> = scene.queries.iter().filter(|q| q.gt.is_some()).collect();
    if planned.is_empty() {
        return checks;
    }
    if let Some(limit) = search_limit {
        let over = planned.iter().filter(|q| q.refined_ms > limit).count();
        let worst = planned.iter().map(|q| q.refined_ms).fold(0.0, f64::max);
        let longest = scene.longest().map_or(String::new(), |q| {
            format!(", longest query {:.2} ms", q.refined_ms)
        });
        checks.push(at(
            "refined search, every query",
            format!("≤ {limit:.0} ms"),
            format!(
                "max {worst:.2} ms{longest}; {over} of {} over",
                planned.len()
            ),
            over == 0,
        ));
    }
    let qualities: Vec<Option<f64>> = planned.iter().map(|q| q.quality(q.refined_m)).collect();
    let below = qualities
        .iter()
        .filter(|v| v.is_none_or(|v| v < QUALITY_PCT))
        .count();
    let worst = qualities
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let mut measured = format!(
        "min {worst:.1} %; {below} of {} below or without a path",
        planned.len()
    );
    let unreferenced = scene.queries.len() - planned.len();
    if unreferenced > 0 {
        measured.push_str(&format!(
            "; {unreferenced} more left out, with no ground truth (see the query table)"
        ));
    }
    checks.push(at(
        "path quality, every query",
        format!("≥ {QUALITY_PCT} %"),
        measured,
        below == 0,
    ));
    let speedups: Vec<Ratio> = planned
        .iter()
        .filter_map(|q| peer_speedup(q, "BITstar"))
        .collect();
    if !speedups.is_empty() {
        checks.push(ratio_check(
            &at,
            "faster than BIT* to 1.05 × ground truth",
            BIT_SPEEDUP,
            &speedups,
            planned.len(),
        ));
    }
    let speedups: Vec<Ratio> = planned.iter().filter_map(|q| a_star_speedup(q)).collect();
    if !speedups.is_empty() {
        checks.push(ratio_check(
            &at,
            "faster than voxel A*",
            A_STAR_SPEEDUP,
            &speedups,
            planned.len(),
        ));
    }
    checks
}

/// Met when every query's ratio is known to reach `target`: a lower bound under it (the peer
/// ran out of budget early) does not count as met.
fn ratio_check(
    at: &dyn Fn(&str, String, String, bool) -> TargetCheck,
    what: &str,
    target: f64,
    ratios: &[Ratio],
    queries: usize,
) -> TargetCheck {
    let short = ratios.iter().filter(|r| r.value < target).count();
    let bounds = ratios.iter().filter(|r| r.at_least).count();
    let least = ratios
        .iter()
        .copied()
        .min_by(|a, b| a.value.total_cmp(&b.value))
        .expect("ratios is not empty");
    let values: Vec<f64> = ratios.iter().map(|r| r.value).collect();
    let median = super::percentile(&values, 0.5);
    let mut measured = format!(
        "min {least}, median {median:.0}× over {} of {queries} queries",
        ratios.len()
    );
    if bounds > 0 {
        measured.push_str(&format!(
            "; {bounds} lower bounds (the peer ran out of time)"
        ));
    }
    if short > 0 {
        measured.push_str(&format!("; {short} under"));
    }
    at(
        what,
        format!("≥ {target:.0}×"),
        measured,
        short == 0 && ratios.len() == queries,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_print_as_bounds_when_the_peer_gave_up() {
        let r = Ratio {
            value: 1234.4,
            at_least: true,
        };
        assert_eq!(r.to_string(), "≥ 1234×");
        let r = Ratio {
            value: 42.04,
            at_least: false,
        };
        assert_eq!(r.to_string(), "42.0×");
    }

    use super::super::queries::Truth;
    use crate::planner::search::Outcome;
    use crate::replay::timing::Spread;

    fn query(
        refined_ms: f64,
        ours_m: f64,
        gt_m: Option<f64>,
        bit_near_ms: Option<f64>,
    ) -> QueryResult {
        QueryResult {
            index: 0,
            longest: false,
            start: [0.0; 3],
            goal: [10.0, 0.0, 0.0],
            straight_m: 10.0,
            outcome: Outcome::Found,
            initial_m: Some(ours_m),
            refined_m: Some(ours_m),
            initial_ms: refined_ms / 2.0,
            refined_ms,
            expansions: 1,
            refined_checks: 1,
            gt: gt_m.map(|len_m| Truth {
                len_m,
                grid_ms: 100.0,
                search_ms: 1000.0,
                expanded: 1,
            }),
            gt_missing: None,
            cloud_gt: None,
            peers: vec![PeerResult {
                index: 0,
                planner: "BITstar".into(),
                budget_s: 1.0,
                first_ms: Some(1.0),
                first_m: Some(ours_m),
                first_checks: 1,
                near_ms: bit_near_ms,
                best_m: Some(ours_m),
                near_checks: 1,
            }],
            grid: None,
        }
    }

    fn scene(name: &str, update_p50: f64, queries: Vec<QueryResult>) -> SceneReport {
        SceneReport {
            scene: name.into(),
            about: String::new(),
            sensor: "lidar".into(),
            frames: 1,
            vertices: 1,
            edges: 1,
            update: Spread {
                count: 1,
                p50: update_p50,
                p90: update_p50,
                max: update_p50,
                mean: update_p50,
            },
            update_ms: vec![update_p50],
            gt_voxel_m: 0.15,
            queries,
            ompl_version: None,
            flights: Vec::new(),
        }
    }

    fn verdicts(checks: &[TargetCheck]) -> Vec<(&str, bool)> {
        checks.iter().map(|c| (c.what.as_str(), c.met)).collect()
    }

    #[test]
    fn every_target_met_when_every_query_meets_it() {
        // 2 ms against BIT*'s 200 ms and the A*'s 1000 ms: 100× and 500×.
        let s = scene(
            "garage",
            19.0,
            vec![query(2.0, 10.1, Some(10.0), Some(200.0))],
        );
        assert!(check(&s).iter().all(|c| c.met), "{:#?}", check(&s));
    }

    #[test]
    fn one_query_short_makes_the_target_short() {
        let s = scene(
            "garage",
            21.0,
            vec![
                query(2.0, 10.0, Some(10.0), Some(200.0)),
                // 6 ms: over the garage's 5 ms; 10.0 / 10.3 = 97.1 %; 30× BIT*.
                query(6.0, 10.3, Some(10.0), Some(180.0)),
            ],
        );
        assert_eq!(
            verdicts(&check(&s)),
            [
                ("graph update p50", false),
                ("refined search, every query", false),
                ("path quality, every query", false),
                ("faster than BIT* to 1.05 × ground truth", false),
                ("faster than voxel A*", true),
            ]
        );
        // The factory's limits are looser.
        let s = scene(
            "factory",
            21.0,
            vec![query(6.0, 10.0, Some(10.0), Some(600.0))],
        );
        assert!(check(&s).iter().all(|c| c.met), "{:#?}", check(&s));
    }

    #[test]
    fn a_peer_out_of_budget_is_a_lower_bound_that_counts_only_above_the_target() {
        // BIT* gave up after its 1 s budget: ≥ 500× at 2 ms, ≥ 10× at 100 ms.
        let fast = scene("lab", 1.0, vec![query(2.0, 10.0, Some(10.0), None)]);
        let bit = |s: &SceneReport| {
            check(s)
                .into_iter()
                .find(|c| c.what.starts_with("faster than BIT*"))
                .unwrap()
        };
        let met = bit(&fast);
        assert!(met.met && met.measured.contains("≥ 500×"), "{met:?}");
        let slow = scene("lab", 1.0, vec![query(100.0, 10.0, Some(10.0), None)]);
        assert!(!bit(&slow).met);
        // A query without a ground truth is left out of quality, and said to be.
        let mut unreferenced = query(2.0, 10.0, None, None);
        unreferenced.peers.clear();
        let s = scene(
            "lab",
            1.0,
            vec![query(2.0, 10.0, Some(10.0), Some(200.0)), unreferenced],
        );
        let quality = check(&s)
            .into_iter()
            .find(|c| c.what.starts_with("path quality"))
            .unwrap();
        assert!(
            quality.met && quality.measured.contains("1 more left out"),
            "{quality:?}"
        );
    }

    #[test]
    fn limits_follow_the_scene() {
        assert_eq!(limits("factory"), (40.0, Some(15.0)));
        assert_eq!(limits("garage_mini"), (20.0, Some(5.0)));
        assert_eq!(limits("lab"), (20.0, None));
    }
}
