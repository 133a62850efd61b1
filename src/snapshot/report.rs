//! A comparison as a short report a person reads: the first divergent frame, a table of the
//! frames that differ, and the graph delta, each list cut to a few lines.

use super::compare::{Comparison, FrameDelta, GraphAt};
use std::fmt::Write as _;

/// How many rows of each list a report shows; `--json` has them all.
pub const ROWS: usize = 12;

fn metres(mm: i64) -> String {
    format!("{:.3}", mm as f64 / 1000.0)
}

fn at(p: &[i64; 3]) -> String {
    format!("({}, {}, {})", metres(p[0]), metres(p[1]), metres(p[2]))
}

fn cell<T: std::fmt::Display>(a: Option<T>, b: Option<T>, delta: i64) -> String {
    let side = |v: Option<T>| v.map_or_else(|| "·".to_string(), |v| v.to_string());
    let change = if delta == 0 {
        String::new()
    } else {
        format!(" ({delta:+})")
    };
    format!("{} → {}{change}", side(a), side(b))
}

fn row(d: &FrameDelta) -> String {
    let (a, b) = (d.a.as_ref(), d.b.as_ref());
    let fingerprints = cell(
        a.map(|f| &f.fingerprint[..8]),
        b.map(|f| &f.fingerprint[..8]),
        0,
    );
    format!(
        "{:>6}  {:<20}  {:<22}  {:<26}  {}",
        d.frame,
        cell(
            a.map(|f| f.vertices),
            b.map(|f| f.vertices),
            d.vertices_delta
        ),
        cell(a.map(|f| f.edges), b.map(|f| f.edges), d.edges_delta),
        cell(a.map(|f| f.path_mm), b.map(|f| f.path_mm), d.path_mm_delta),
        fingerprints
    )
}

/// The report; `a` and `b` name the two sides (e.g. `golden` and `this replay`).
pub fn render(c: &Comparison, a: &str, b: &str) -> String {
    let mut s = String::new();
    let Some(first) = c.first_divergent_frame else {
        let _ = writeln!(
            s,
            "identical: {} frames, every fingerprint the same",
            c.frames_a
        );
        return s;
    };
    let _ = writeln!(
        s,
        "first divergent frame: {first} ({} of {} frames differ; {a}: {} frames, {b}: {})",
        c.frames.len(),
        c.frames_a.max(c.frames_b),
        c.frames_a,
        c.frames_b
    );
    let _ = writeln!(
        s,
        "{:>6}  {:<20}  {:<22}  {:<26}  fingerprint",
        "frame", "vertices", "edges", "path mm"
    );
    for d in c.frames.iter().take(ROWS) {
        let _ = writeln!(s, "{}", row(d));
    }
    if c.frames.len() > ROWS {
        let _ = writeln!(s, "   ... {} more frames differ", c.frames.len() - ROWS);
    }
    if let Some(step) = &c.step {
        let before = match &c.last_shared {
            None => "the empty graph before frame 0".to_string(),
            Some(f) => format!(
                "the graph both had after frame {} ({} vertices, {} edges)",
                f.frame, f.vertices, f.edges
            ),
        };
        let golden_went = c.frames[0]
            .a
            .as_ref()
            .map(|f| format!("; {a} went to {} vertices, {} edges", f.vertices, f.edges))
            .unwrap_or_default();
        let title = format!("{b} alone at frame {first}, from {before}{golden_went}:");
        graph_section(&mut s, step, &title);
    }
    match &c.graph {
        Some(g) => {
            let place = if g.at_divergence {
                String::new()
            } else {
                " (the first frame from the divergence on where both keep a graph)".to_string()
            };
            let title = format!("graph at frame {}{place}, {a} → {b}:", g.frame);
            graph_section(&mut s, g, &title);
        }
        None => {
            let _ = writeln!(s, "no frame at or after {first} has a graph on both sides");
        }
    }
    s
}

fn graph_section(s: &mut String, g: &GraphAt, title: &str) {
    let d = &g.delta;
    let _ = writeln!(s, "{title}");
    let _ = writeln!(
        s,
        "  vertices: {} added, {} removed, {} moved more than {} mm, {} retyped, {} the same under another id; \
         edges: {} added, {} removed",
        d.vertices_added.len(),
        d.vertices_removed.len(),
        d.vertices_moved.len(),
        g.tolerance_mm,
        d.vertices_retyped.len(),
        d.vertices_renumbered.len(),
        d.edges_added.len(),
        d.edges_removed.len()
    );
    let mut lines: Vec<String> = Vec::new();
    let mut list = |items: Vec<String>| {
        let more = items.len().saturating_sub(ROWS);
        lines.extend(items.into_iter().take(ROWS));
        if more > 0 {
            lines.push(format!("  ... {more} more"));
        }
    };
    let vertex = |sign: &str, (id, v): &(u64, super::graph::Vertex)| {
        format!(
            "  {sign} vertex {id}, layer {} at {} {}",
            v.layer,
            at(&v.mm),
            v.kind
        )
    };
    list(d.vertices_added.iter().map(|v| vertex("+", v)).collect());
    list(d.vertices_removed.iter().map(|v| vertex("-", v)).collect());
    list(
        d.vertices_moved
            .iter()
            .map(|m| {
                format!(
                    "  ~ vertex {} moved {:.0} mm, {} → {}",
                    m.id,
                    m.distance_mm,
                    at(&m.from_mm),
                    at(&m.to_mm)
                )
            })
            .collect(),
    );
    list(
        d.vertices_retyped
            .iter()
            .map(|r| {
                format!(
                    "  ~ vertex {}: layer {} {} → layer {} {}",
                    r.id, r.from.layer, r.from.kind, r.to.layer, r.to.kind
                )
            })
            .collect(),
    );
    list(
        d.edges_added
            .iter()
            .map(|(x, y)| format!("  + edge {x}–{y}"))
            .collect(),
    );
    list(
        d.edges_removed
            .iter()
            .map(|(x, y)| format!("  - edge {x}–{y}"))
            .collect(),
    );
    for l in lines {
        let _ = writeln!(s, "{l}");
    }
    let length = |p: &[[i64; 3]]| {
        p.windows(2)
            .map(|w| {
                let d = |k: usize| (w[1][k] - w[0][k]) as f64;
                (d(0).powi(2) + d(1).powi(2) + d(2).powi(2)).sqrt()
            })
            .sum::<f64>()
            .round() as i64
    };
    if g.path_mm_a.is_empty() && g.path_mm_b.is_empty() {
        let _ = writeln!(s, "  path: none on either side");
    } else {
        let _ = writeln!(
            s,
            "  path: {} m with {} waypoints → {} m with {}",
            metres(length(&g.path_mm_a)),
            g.path_mm_a.len(),
            metres(length(&g.path_mm_b)),
            g.path_mm_b.len()
        );
    }
}
