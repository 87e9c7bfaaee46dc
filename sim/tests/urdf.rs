//! The bundled wheelchair URDF passes the reference parser (`check_urdf` from liburdfdom-tools),
//! and bad URDF files give errors that name the file and the fault.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

use sim::{Pose2, SimError, SimWorld, WheelchairConfig, WheelchairModel, WorldConfig};

fn urdf() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/wheelchair.urdf")
}

#[test]
fn check_urdf_accepts_the_bundled_model() {
    let out = match Command::new("check_urdf").arg(urdf()).output() {
        Ok(out) => out,
        Err(e) if std::env::var_os("CI").is_none() => {
            eprintln!(
                "skipped: `check_urdf` is not installed ({e}); install liburdfdom-tools \
                 (scripts/setup.sh does)"
            );
            return;
        }
        Err(e) => panic!(
            "`check_urdf` could not run ({e}): install the Debian package liburdfdom-tools \
             (scripts/setup.sh does)"
        ),
    };
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "check_urdf failed:\n{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("Successfully Parsed XML"), "{text}");
    assert!(
        text.contains("root Link: base_link has 7 child(ren)"),
        "{text}"
    );
}

#[test]
fn the_model_has_the_product_class_dimensions() {
    let model = WheelchairModel::from_file(&urdf(), &WheelchairConfig::default()).unwrap();
    let g = model.drive_geometry().unwrap();
    assert!((g.wheel_radius_m - 0.165).abs() < 1e-9);
    assert!((g.track_m - 0.54).abs() < 1e-9);
    assert!((g.mass_kg - 200.0).abs() < 1e-9);
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn load_err(path: &Path) -> String {
    WheelchairModel::from_file(path, &WheelchairConfig::default())
        .unwrap_err()
        .to_string()
}

#[test]
fn a_missing_file_names_the_path() {
    let err = load_err(Path::new("/nonexistent/chair.urdf"));
    assert!(err.contains("/nonexistent/chair.urdf"), "{err}");
    let mut world = SimWorld::from_boxes(&[], 0.0, &WorldConfig::default()).unwrap();
    let e = world
        .spawn_wheelchair(
            Path::new("/nonexistent/chair.urdf"),
            Pose2::default(),
            &WheelchairConfig::default(),
        )
        .unwrap_err();
    assert!(matches!(e, SimError::Io { .. }), "{e:?}");
}

#[test]
fn malformed_xml_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "bad.urdf",
        "<robot name=\"r\"><link name=\"a\">",
    );
    let err = load_err(&p);
    assert!(
        err.contains("bad.urdf") && err.contains("not a valid URDF"),
        "{err}"
    );
}

#[test]
fn a_joint_to_a_missing_link_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(urdf()).unwrap().replace(
        "<child link=\"left_wheel\"/>",
        "<child link=\"left_whee1\"/>",
    );
    let p = write(dir.path(), "typo.urdf", &text);
    let err = load_err(&p);
    assert!(
        err.contains("typo.urdf")
            && err.contains("left_wheel_joint")
            && err.contains("`left_whee1`, which is not defined"),
        "{err}"
    );
}

#[test]
fn a_missing_drive_joint_is_reported() {
    let config = WheelchairConfig {
        left_wheel_joint: "left_drive".into(),
        ..WheelchairConfig::default()
    };
    let err = WheelchairModel::from_file(&urdf(), &config)
        .unwrap_err()
        .to_string();
    assert!(err.contains("`left_drive` is not defined"), "{err}");
}

#[test]
fn a_link_without_mass_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(urdf())
        .unwrap()
        .replace("<mass value=\"80.0\"/>", "<mass value=\"0\"/>");
    let p = write(dir.path(), "massless.urdf", &text);
    let err = load_err(&p);
    assert!(err.contains("`occupant`") && err.contains("mass"), "{err}");
}
