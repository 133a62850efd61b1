//! Regression: serde_json parsed floats to within an ulp only, so a vertex position read back
//! from events.jsonl could round to the other millimetre and a checkpoint could resume from a
//! slightly other state. With exact parsing every f64 written comes back bit for bit.

use airfar::planner::vgraph::global::{GraphEvent, Reason};
use airfar::replay::trace::EventLine;
use rand::{Rng, SeedableRng};

#[test]
fn every_position_in_an_event_reads_back_bit_for_bit() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for _ in 0..20_000 {
        // Positions like the planner's: cell centres plus float noise, up to a few km.
        let mut p =
            || rng.random_range(-3000.0..3000.0f64) * 0.075 + rng.random_range(-1e-12..1e-12);
        let line = EventLine {
            frame: 3,
            event: GraphEvent::VertexMoved {
                id: 9,
                from: [p(), p(), p()],
                to: [p(), p(), p()],
                reason: Reason::Refiltered,
            },
        };
        let text = serde_json::to_string(&line).unwrap();
        let back: EventLine = serde_json::from_str(&text).unwrap();
        let bits = |l: &EventLine| match &l.event {
            GraphEvent::VertexMoved { from, to, .. } => [from, to].map(|p| p.map(f64::to_bits)),
            _ => unreachable!(),
        };
        assert_eq!(bits(&back), bits(&line), "{text}");
    }
}
