//! The bundled model on a floor it never saw: a house generated in the test, its rooms rendered
//! and described, each description scored against every room of the floor. The intended room
//! must come first far more often than chance.

#![allow(clippy::unwrap_used)]

use crate::scorer_common::bundled_manifest;
use agent::scorer::{BackendChoice, OnnxScorer, Scorer, ScorerConfig, render_floor_views};
use benchmark::describe::{
    Annotations, Describer, Setting, TemplateDescriber, floor_facts, room_rng,
};
use scenes::Dataset;
use scenes::synth::{SynthConfig, generate_dataset};

#[test]
fn generated_floor_is_scored_well_above_chance() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A seed the training data never used (training houses come from seed 0).
    generate_dataset(dir.path(), 1, 987_654, &SynthConfig::default()).expect("generate a house");
    let dataset = Dataset::open(dir.path()).expect("open");
    let id = dataset
        .floors()
        .expect("floors")
        .into_iter()
        .next()
        .expect("a floor");
    let floor = dataset.load_floor(&id).expect("load");
    let scan = dataset.scan(&id.scan_id).expect("scan");
    let annotations = Annotations::read_scan(&scan.dir).expect("sidecar");
    assert!(annotations.is_some(), "the generator writes a sidecar");
    let facts = floor_facts(&floor, &floor.door_graph(), annotations.as_ref());
    let views = render_floor_views(&floor, &sim::ViewConfig::default()).expect("render");
    let k = views.rooms.len();
    assert!(k >= 5, "{k} rooms");
    let scorer = OnnxScorer::open(
        &bundled_manifest(),
        ScorerConfig {
            backend: BackendChoice::Tract,
            ..ScorerConfig::default()
        },
    )
    .expect("open the bundled model");
    let describer = TemplateDescriber::default();
    let mut hits = 0usize;
    let mut type_hits = 0usize;
    for (room, f) in facts.iter().enumerate() {
        let mut rng = room_rng(1, &id.scan_id, id.level, f.region, Setting::Detailed);
        let text = describer.describe(&facts, room, Setting::Detailed, &mut rng);
        let p = scorer.probabilities(&views, &text).expect("score");
        let best = (0..k)
            .max_by(|&a, &b| p[a].total_cmp(&p[b]))
            .expect("rooms");
        hits += usize::from(views.rooms[best].region == f.region);
        let best_label = facts
            .iter()
            .find(|r| r.region == views.rooms[best].region)
            .map(|r| r.label);
        type_hits += usize::from(best_label == Some(f.label));
    }
    let top1 = hits as f64 / facts.len() as f64;
    let chance = 1.0 / k as f64;
    assert!(
        top1 >= 4.0 * chance,
        "top-1 {top1:.3} vs chance {chance:.3} over {k} rooms"
    );
    assert!(
        type_hits * 2 > facts.len(),
        "room type right for {type_hits} of {}",
        facts.len()
    );
}
