//! The properties the fuzz targets check, one function per reader: any input gives a value or
//! an error, never a panic, and a value read writes back to text that reads the same. The
//! targets call these; `cargo test` replays every committed seed and finding through them
//! (`tests/cli/fuzz_seeds.rs`), so CI checks the fuzzers' findings without running a fuzzer.

use std::path::Path;

use scenes::house::HouseFile;
use scenes::ply::{PlyEncoding, parse_region_mesh, write_region_mesh_to};

/// The `.house` reader: a parsed file converts to a house and writes text that parses back to
/// the same records.
pub fn house(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(file) = HouseFile::parse(text, Path::new("fuzz.house")) else {
        return;
    };
    let house = file.to_house().expect("a parsed file converts");
    let written = file.write();
    let again =
        HouseFile::parse(&written, Path::new("written.house")).expect("written text parses");
    assert_eq!(
        again, file,
        "the written text reads back to the same records"
    );
    for floor in house.floors() {
        let _ = floor.door_graph();
        for r in &floor.regions {
            let _ = (r.area_m2(), r.contains_xy([0.0, 0.0]), r.centroid_xy());
        }
    }
    let back = HouseFile::from_house(&house)
        .to_house()
        .expect("records from a house convert");
    assert_eq!(back.regions.len(), house.regions.len());
}

/// The region mesh reader: a mesh read writes and reads back unchanged.
pub fn ply(data: &[u8]) {
    let Ok(mesh) = parse_region_mesh(data, Path::new("fuzz.ply")) else {
        return;
    };
    let mut bytes = Vec::new();
    write_region_mesh_to(
        &mut bytes,
        &mesh,
        PlyEncoding::BinaryLittleEndian,
        Path::new("w.ply"),
    )
    .expect("a mesh read writes");
    let again = parse_region_mesh(&bytes, Path::new("w.ply")).expect("a written mesh reads");
    // NaN normals or texture coordinates are kept as read, so compare bit patterns.
    assert_eq!(again.faces, mesh.faces);
    assert_eq!(again.vertices.len(), mesh.vertices.len());
    for (a, b) in again.vertices.iter().zip(&mesh.vertices) {
        assert_eq!(a.position, b.position);
        assert_eq!(a.color, b.color);
        assert_eq!(a.normal.map(f32::to_bits), b.normal.map(f32::to_bits));
        assert_eq!(a.texcoord.map(f32::to_bits), b.texcoord.map(f32::to_bits));
    }
}

/// The score-file reader: every row it accepts is a valid probability row with its label in
/// range, and conformal sets can be formed on the rows.
pub fn scorefile(data: &[u8]) {
    let Ok(rows) = benchmark::scorefile::parse(data, Path::new("fuzz.jsonl")) else {
        return;
    };
    assert_eq!(rows.probs.len(), rows.labels.len());
    assert_eq!(rows.probs.len(), rows.lines.len());
    for (p, l) in rows.probs.iter().zip(&rows.labels) {
        agent::conformal::validate_probs(0, p).expect("an accepted row is valid");
        if let Some(l) = l {
            assert!(*l < p.len(), "an accepted label is in range");
        }
    }
    if let Ok(Some(labels)) = rows.labels_all_or_none(Path::new("fuzz.jsonl")) {
        use rand_chacha::rand_core::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let method = agent::conformal::Method::Lac;
        if let Ok(c) = agent::conformal::Calibration::fit(method, &rows.probs, &labels, &mut rng)
            && let Ok(p) = c.predictor(0.1)
        {
            let sets = p
                .predict_all(&rows.probs, &mut rng)
                .expect("valid rows predict");
            let _ = agent::conformal::SetSizes::of(&sets);
        }
    }
}

/// The experiment's configuration reader: an accepted file validates, prints as TOML and reads
/// back to the same configuration.
pub fn config(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let base = experiment::ExperimentConfig::quick();
    for base in [experiment::ExperimentConfig::default(), base] {
        let Ok(c) = experiment::ExperimentConfig::from_toml_over(&base, text, "fuzz.toml") else {
            continue;
        };
        c.validate().expect("an accepted configuration is valid");
        let again = experiment::ExperimentConfig::from_toml(&c.to_toml(), "printed")
            .expect("a printed configuration reads");
        // Compared as text: a NaN knob is a value the configuration may hold but not equal.
        assert_eq!(
            again.to_toml(),
            c.to_toml(),
            "the printed configuration reads back the same"
        );
        let _ = c.fingerprint();
    }
}
