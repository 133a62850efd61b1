//! Summaries of times measured around the planner (per frame, per query): the middle, the
//! tail and the worst, as the reports print them.

use serde::{Deserialize, Serialize};

/// The middle, the tail and the worst of a set of times.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    pub count: usize,
    pub p50: f64,
    pub p90: f64,
    pub max: f64,
    pub mean: f64,
}

impl Spread {
    pub fn of(values: &[f64]) -> Spread {
        let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        let mean = if finite.is_empty() {
            f64::NAN
        } else {
            finite.iter().sum::<f64>() / finite.len() as f64
        };
        Spread {
            count: finite.len(),
            p50: percentile(&finite, 0.5),
            p90: percentile(&finite, 0.9),
            max: percentile(&finite, 1.0),
            mean,
        }
    }
}

/// The value at fraction `p` of the sorted values (nearest rank); NaN for none.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * p).round() as usize]
}
