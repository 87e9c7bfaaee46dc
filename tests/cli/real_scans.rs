//! The whole path on a scan in the conventions of the released Matterport3D files
//! (`scenes/tests/data/mp3d/fixtureMP3D`: `F` floor surfaces, raw category ids in binary region
//! meshes, a region on no level, a door to no region, ...): its summary with the reader's
//! warnings, its map, a scored floor and episodes, without and with the drive.

use std::path::{Path, PathBuf};

use crate::util::swpc;

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/tests/data/mp3d/fixtureMP3D")
}

/// Runs `swpc args`, which must succeed; returns stdout and stderr.
fn run_ok(args: &[&str]) -> (String, String) {
    let out = swpc(args);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "swpc {args:?} failed:\n{stdout}{stderr}"
    );
    (stdout, stderr)
}

#[test]
fn scenes_info_lists_every_room_with_its_area_and_prints_the_warnings() {
    let scan = fixture();
    let scan_s = scan.to_str().unwrap();
    let (text, stderr) = run_ok(&["scenes", "info", scan_s]);
    assert!(
        text.contains("scan fixtureMP3D: 2 level(s), 3 region(s), 2 portal(s), 15 object(s)"),
        "{text}"
    );
    for row in ["hallway", "kitchen", "bedroom"] {
        assert!(text.contains(row), "{row}: {text}");
    }
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("warning: "))
        .collect();
    assert_eq!(warnings.len(), 6, "{stderr}");
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("fixtureMP3D.house:6:")
                && w.contains("region 1 has 2 floor polygons")),
        "{stderr}"
    );

    let (json, _) = run_ok(&["scenes", "info", scan_s, "--json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let rooms = v["levels"][0]["regions"].as_array().unwrap();
    let areas: Vec<f64> = rooms
        .iter()
        .map(|r| r["area_m2"].as_f64().unwrap())
        .collect();
    assert_eq!(areas.len(), 3);
    assert!(
        (areas[0] - 16.0).abs() < 1e-9 && (areas[1] - 12.92).abs() < 1e-9,
        "{areas:?}"
    );
    assert!((areas[2] - 15.2).abs() < 1e-9, "{areas:?}");
    assert_eq!(rooms[2]["height_m"], 2.5);
    assert_eq!(v["levels"][1]["regions"].as_array().unwrap().len(), 0);
    assert_eq!(v["warnings"].as_array().unwrap().len(), 6);
}

#[test]
fn render_map_draws_every_room() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map.png");
    let (text, _) = run_ok(&[
        "render",
        "--scene",
        fixture().to_str().unwrap(),
        "--map",
        "--size",
        "480",
        "--out",
        map.to_str().unwrap(),
    ]);
    assert!(text.contains("480"), "{text}");
    let file = std::fs::File::open(&map).unwrap();
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let (w, h) = (info.width as usize, info.height as usize);
    // 12 m by 4 m: three times as wide as deep, give or take the margins.
    assert_eq!(w, 480);
    assert!(h > 100 && h < 240, "{w} x {h}");
    // Each room's floor colour appears in its third of the map (the hallway's grey-brown, the
    // kitchen's pale stone, the bedroom's dark wood), and the bed's red in the bedroom's: the
    // meshes were read, faces classified and the ceilings left out.
    let pixel = |x: usize, y: usize| {
        let i = 3 * (y * w + x);
        [buf[i], buf[i + 1], buf[i + 2]]
    };
    let third = |k: usize, test: &dyn Fn([u8; 3]) -> bool| {
        (0..h).any(|y| (k * w / 3..(k + 1) * w / 3).any(|x| test(pixel(x, y))))
    };
    let near = |c: [u8; 3], want: [u8; 3], tol: i32| {
        c.iter()
            .zip(want)
            .all(|(&a, b)| (i32::from(a) - i32::from(b)).abs() <= tol)
    };
    assert!(third(0, &|c| near(c, [150, 140, 120], 40)), "hallway floor");
    assert!(third(1, &|c| near(c, [205, 200, 185], 40)), "kitchen floor");
    assert!(third(2, &|c| near(c, [120, 88, 60], 40)), "bedroom floor");
    assert!(
        third(2, &|c| c[0] > 110 && c[1] < 70 && c[2] < 70),
        "the bed"
    );
}

#[test]
fn a_floor_of_the_scan_is_scored() {
    let (json, _) = run_ok(&[
        "score",
        "--scene",
        fixture().to_str().unwrap(),
        "--text",
        "Could you take me to the bedroom with the red bed?",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let rooms = v["rooms"].as_array().unwrap();
    // The bundled model puts the bedroom, with its bed, first.
    assert_eq!(rooms[0]["region"], 2, "{json}");
    let mut regions: Vec<u64> = rooms
        .iter()
        .map(|r| r["region"].as_u64().unwrap())
        .collect();
    regions.sort_unstable();
    assert_eq!(regions, [0, 1, 2]);
    let total: f64 = rooms.iter().map(|r| r["prob"].as_f64().unwrap()).sum();
    assert!((total - 1.0).abs() < 1e-4, "{json}");
    for r in rooms {
        let label = r["label"].as_str().unwrap();
        assert!(["hallway", "kitchen", "bedroom"].contains(&label), "{json}");
    }
}

/// A `calibration.json` in `dir` whose scores of 1 give q_hat = 1 for the paper's rule: every
/// room is in every set, so the agent asks and the person names the room.
fn every_room_calibration(dir: &Path) -> PathBuf {
    let path = dir.join("calibration.json");
    std::fs::write(
        &path,
        format!(
            "{{\"config_fingerprint\": \"test\", \"pooled\": {{\"lac-plus1\": [{}]}}}}",
            vec!["1.0"; 20].join(", ")
        ),
    )
    .unwrap();
    path
}

#[test]
fn an_episode_without_the_drive_and_one_driven_to_the_bedroom() {
    let scan = fixture();
    let scan_s = scan.to_str().unwrap();
    let (json, _) = run_ok(&["episode", "--scene", scan_s, "--target", "2", "--no-drive"]);
    let o: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(o["rooms_on_floor"], 3, "{json}");
    assert!(o["set_size"].as_u64().unwrap() >= 1, "{json}");

    // From the hallway through the kitchen into the bedroom: two doors.
    let tmp = tempfile::tempdir().unwrap();
    let calibration = every_room_calibration(tmp.path());
    let (json, _) = run_ok(&[
        "episode",
        "--scene",
        scan_s,
        "--target",
        "2",
        "--setting",
        "brief",
        "--seed",
        "3",
        "--calibration",
        calibration.to_str().unwrap(),
    ]);
    let o: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(o["chosen"], 2, "{json}");
    assert_eq!(o["set_size"], 3, "{json}");
    assert_eq!(o["navigation_success"], true, "{json}");
    assert_eq!(o["task_success"], true, "{json}");
    let shortest = o["shortest_path_m"].as_f64().unwrap();
    assert!(shortest > 6.0, "{json}");
    assert!(o["spl"].as_f64().unwrap() > 0.5, "{json}");
}
