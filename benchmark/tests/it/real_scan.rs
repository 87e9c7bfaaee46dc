//! A scan in the released Matterport3D files' conventions keeps the reader's warnings with its
//! floor, so that a run can report what it accepted.

use std::path::Path;

use benchmark::episode::FloorScene;
use scenes::Dataset;
use sim::ViewConfig;

#[test]
fn the_reader_s_warnings_reach_the_floor_scene() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/tests/data/mp3d");
    let dataset = Dataset::open(&data).unwrap();
    let id = dataset.floors().unwrap().into_iter().next().unwrap();
    let scene = FloorScene::load(&dataset, &id, &ViewConfig::default()).unwrap();
    assert!(!scene.warnings.is_empty(), "no warnings kept");
    for w in &scene.warnings {
        // "<file>:<line>: what".
        assert!(w.contains(".house:"), "{w}");
    }
}
