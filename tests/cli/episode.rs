//! `swpc episode` on a hand-built floor of three rooms in a row: the chair starts in the
//! hallway and must pass through the living room, so through two doors, to reach the bedroom.

use std::collections::BTreeMap;
use std::path::Path;

use scenes::{Mpcat40, RegionLabel, RegionMesh, fixture};
use sim::fixture::{append_box, append_quad};

use crate::util::swpc;

const H: f64 = 2.5;
const T: f64 = 0.1;
const WALL: [u8; 3] = [210, 210, 210];

/// A room's floor, its south and north walls, and optionally a west wall (solid) and an east
/// wall with a 1 m door centred at y = 2 (`door`) or solid.
fn room_mesh(x0: f64, x1: f64, floor: [u8; 3], west: bool, east_door: Option<bool>) -> RegionMesh {
    let mut m = RegionMesh::default();
    append_quad(
        &mut m,
        [
            [x0, 0.0, 0.0],
            [x1, 0.0, 0.0],
            [x1, 4.0, 0.0],
            [x0, 4.0, 0.0],
        ],
        floor,
        Mpcat40::Floor,
    );
    append_box(&mut m, [x0, -T, 0.0], [x1, 0.0, H], WALL, Mpcat40::Wall);
    append_box(
        &mut m,
        [x0, 4.0, 0.0],
        [x1, 4.0 + T, H],
        WALL,
        Mpcat40::Wall,
    );
    if west {
        append_box(
            &mut m,
            [x0 - T, -T, 0.0],
            [x0, 4.0 + T, H],
            WALL,
            Mpcat40::Wall,
        );
    }
    match east_door {
        Some(true) => {
            append_box(&mut m, [x1, -T, 0.0], [x1 + T, 1.5, H], WALL, Mpcat40::Wall);
            append_box(
                &mut m,
                [x1, 2.5, 0.0],
                [x1 + T, 4.0 + T, H],
                WALL,
                Mpcat40::Wall,
            );
            append_box(
                &mut m,
                [x1, 1.5, 2.1],
                [x1 + T, 2.5, H],
                WALL,
                Mpcat40::Wall,
            );
        }
        Some(false) => append_box(
            &mut m,
            [x1, -T, 0.0],
            [x1 + T, 4.0 + T, H],
            WALL,
            Mpcat40::Wall,
        ),
        None => {}
    }
    m
}

/// Writes the three-room scan under `root` and returns its folder.
fn three_rooms(root: &Path) -> std::path::PathBuf {
    let door =
        |index, a, x: f64| fixture::door(index, [a, a + 1], [x, 1.5, 0.0], [x + T, 2.5, 2.1]);
    let room = |index, label, x0: f64, x1: f64| {
        fixture::rect_region(index, label, [x0, 0.0], [x1, 4.0], H)
    };
    let mut meshes = BTreeMap::new();
    meshes.insert(0, room_mesh(0.0, 4.0, [150, 150, 150], true, Some(true)));
    meshes.insert(1, room_mesh(4.1, 8.0, [110, 110, 150], false, Some(true)));
    let mut m2 = room_mesh(8.1, 12.0, [150, 110, 70], false, Some(false));
    append_box(
        &mut m2,
        [10.0, 0.5, 0.0],
        [11.8, 2.5, 0.55],
        [200, 40, 40],
        Mpcat40::Bed,
    );
    meshes.insert(2, m2);
    if let Some(m1) = meshes.get_mut(&1) {
        append_box(
            m1,
            [5.0, 3.0, 0.0],
            [7.0, 3.9, 0.8],
            [40, 40, 160],
            Mpcat40::Sofa,
        );
    }
    let house = fixture::house(
        "three_rooms",
        fixture::level([-T, -T, 0.0], [12.0 + T, 4.0 + T, H]),
        vec![
            room(0, RegionLabel::Hallway, 0.0, 4.0),
            room(1, RegionLabel::LivingRoom, 4.1, 8.0),
            room(2, RegionLabel::Bedroom, 8.1, 12.0),
        ],
        vec![door(0, 0, 4.0), door(1, 1, 8.0)],
        vec![
            fixture::box_object(0, 1, Mpcat40::Sofa, [5.0, 3.0, 0.0], [7.0, 3.9, 0.8]),
            fixture::box_object(1, 2, Mpcat40::Bed, [10.0, 0.5, 0.0], [11.8, 2.5, 0.55]),
        ],
    );
    scenes::dataset::write_scan(root, &house, &meshes).expect("the scan is written")
}

/// A `calibration.json` in `dir` whose scores of 1 give q_hat = 1 for the paper's rule: every
/// room is in every set.
fn every_room_calibration(dir: &Path) -> std::path::PathBuf {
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
fn the_chair_drives_through_two_doors() {
    let tmp = tempfile::tempdir().unwrap();
    let scan = three_rooms(tmp.path());
    // Every room in the set, so the agent always asks and the person names the bedroom from
    // the agent's words; what is tested is the drive.
    let calibration = every_room_calibration(tmp.path());
    let mcap = tmp.path().join("episode.mcap");
    let out = swpc(&[
        "episode",
        "--scene",
        scan.to_str().unwrap(),
        "--level",
        "0",
        "--target",
        "2",
        "--setting",
        "brief",
        "--seed",
        "3",
        "--calibration",
        calibration.to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let o: serde_json::Value = serde_json::from_str(&stdout).expect("JSON outcome");
    assert_eq!(o["chosen"], 2, "{stdout}");
    assert_eq!(o["questions"], 1, "{stdout}");
    assert_eq!(o["asked_help"], true);
    assert_eq!(o["set_size"], 3);
    assert_eq!(o["rooms_on_floor"], 3);
    assert_eq!(o["recognition_success"], true);
    assert_eq!(o["navigation_success"], true, "{stdout}");
    assert_eq!(o["task_success"], true, "{stdout}");
    assert_eq!(o["failure_reason"], "none");
    // From the hallway's middle to inside the bedroom is more than 6 m, through both doors.
    let driven = o["path_length_m"].as_f64().unwrap();
    let shortest = o["shortest_path_m"].as_f64().unwrap();
    assert!(shortest > 6.0 && driven >= shortest * 0.9, "{stdout}");
    assert!(o["spl"].as_f64().unwrap() > 0.5, "{stdout}");
    assert!(mcap.is_file());

    // A room that is not on the floor is a clear error.
    let out = swpc(&[
        "episode",
        "--scene",
        scan.to_str().unwrap(),
        "--level",
        "0",
        "--target",
        "9",
        "--setting",
        "brief",
        "--calibration",
        calibration.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("region 9 is not on"));
}

/// The JSON outcome of `swpc episode --scene <scan> --target 1 --no-drive <extra>`, which must
/// succeed.
fn outcome_without_drive(scan: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "episode",
        "--scene",
        scan.to_str().unwrap(),
        "--target",
        "1",
        "--no-drive",
    ];
    args.extend_from_slice(extra);
    let out = swpc(&args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&stdout).expect("JSON outcome")
}

#[test]
fn an_episode_runs_on_a_fresh_clone_with_the_bundled_calibration() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("scenes");
    crate::util::generate_house(&root, 5);
    let scan = root.join("synth-s5-h0000");
    // No --calibration and no earlier `swpc experiment`: the calibration beside the bundled
    // model's manifest is used.
    let o = outcome_without_drive(&scan, &[]);
    assert_eq!(o["method"], "lac-plus1", "the paper's rule by default");
    assert!(o["set_size"].as_u64().unwrap() >= 1, "never empty: {o}");

    // The risk-control rule runs from the same bundled file (its threshold and the scores of
    // the sets it offers): it acts alone on one room, or asks with two or more.
    let o = outcome_without_drive(&scan, &["--method", "ask-when-unsure"]);
    assert_eq!(o["method"], "ask-when-unsure");
    let size = o["set_size"].as_u64().unwrap();
    let questions = o["questions"].as_u64().unwrap();
    assert!(
        (size == 1 && questions == 0) || (size >= 2 && questions >= 1),
        "{o}"
    );
}

/// Runs `swpc episode --user terminal` on the three-room floor (every room in the set), with
/// `typed` on standard input; returns the outcome and what the person saw.
fn at_the_keyboard(tmp: &Path, typed: &str) -> (serde_json::Value, String) {
    use std::io::Write;
    let scan = three_rooms(tmp);
    let calibration = every_room_calibration(tmp);
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_swpc"))
        .args([
            "episode",
            "--user",
            "terminal",
            "--no-drive",
            "--target",
            "2",
        ])
        .arg("--scene")
        .arg(&scan)
        .arg("--calibration")
        .arg(&calibration)
        .arg("--map-dir")
        .arg(tmp.join("maps"))
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(typed.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{stdout}\n{stderr}");
    let outcome = serde_json::from_str(&stdout).expect("JSON outcome");
    (outcome, stderr)
}

#[test]
fn a_person_at_the_keyboard_answers_and_sees_the_lettered_map() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, seen) = at_the_keyboard(tmp.path(), "Take me to the bedroom, please.\nmap\nA\n");
    // The options worded as the agent says them, then the map on request, then the pick.
    assert!(seen.contains("Where would you like to go?"), "{seen}");
    assert!(
        seen.contains("Is it A: ") && seen.contains("  A: "),
        "{seen}"
    );
    let map = tmp.path().join("maps/options-1.png");
    assert!(seen.contains(&map.display().to_string()), "{seen}");
    let png = std::fs::read(&map).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(o["questions"], 1, "{o}");
    assert_eq!(o["dialogue_end"], "picked", "{o}");
    assert!(o["chosen"].as_u64().is_some(), "{o}");
    // The map request is in the transcript, as the person said it.
    let turns = o["transcript"].as_array().unwrap();
    assert!(turns.iter().any(|t| t["text"] == "map"), "{o}");

    // A person who types nothing: the agent asks, hears nothing, and gives up without a panic.
    let tmp = tempfile::tempdir().unwrap();
    let (o, _) = at_the_keyboard(tmp.path(), "");
    assert_eq!(o["dialogue_end"], "gave_up", "{o}");
}
