//! Golden tests of the top-down renderer on the hand-built two-room floor: known colours at
//! known pixels, framing on the region, the ceiling cut away, neighbours seen through the door,
//! and byte-identical output across runs and thread counts.

#![allow(clippy::unwrap_used)]

use sim::fixture::{
    BED_COLOR, BEDROOM_FLOOR_COLOR, CEILING_COLOR, LIVING_FLOOR_COLOR, TABLE_COLOR, WALL_COLOR,
    two_room_floor,
};
use sim::{RgbImage, TopDownScene, ViewConfig, render_floor_map, render_region_views};

/// The colour a horizontal, upward face of `color` gets under the default light.
fn lit_from_above(color: [u8; 3]) -> [u8; 3] {
    let c = ViewConfig::default();
    let l = c.light_dir;
    let lz = l[2] / (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
    let shade = (c.ambient + (1.0 - c.ambient) * lz) as f32;
    color.map(|v| (f32::from(v) * shade).round() as u8)
}

fn pixel_at(scene: &TopDownScene, img: &RgbImage, region: usize, x: f64, y: f64) -> [u8; 3] {
    let frame = scene.region_frame(region).unwrap();
    let (c, r) = frame.world_to_pixel(x, y).unwrap();
    img.pixel(c, r).unwrap()
}

#[test]
fn known_colours_at_known_pixels() {
    let (floor, meshes) = two_room_floor(0.9);
    let config = ViewConfig::default();
    let scene = TopDownScene::new(&floor, &meshes, &config).unwrap();
    let bedroom = scene.render_region(0).unwrap();
    assert_eq!((bedroom.width, bedroom.height), (224, 224));
    // The bed's top, the bedroom floor, and the living-room floor seen through the door.
    assert_eq!(
        pixel_at(&scene, &bedroom, 0, 1.5, 1.25),
        lit_from_above(BED_COLOR)
    );
    assert_eq!(
        pixel_at(&scene, &bedroom, 0, 3.0, 3.5),
        lit_from_above(BEDROOM_FLOOR_COLOR)
    );
    assert_eq!(
        pixel_at(&scene, &bedroom, 0, 4.2, 2.0),
        lit_from_above(LIVING_FLOOR_COLOR)
    );
    // Walls are cut at 2 m; from above one looks down into them onto their base, lit from the
    // side the camera sees (faces are two-sided), so walls read as pale bands.
    assert_eq!(
        pixel_at(&scene, &bedroom, 0, -0.05, 2.0),
        lit_from_above(WALL_COLOR)
    );
    assert_eq!(
        pixel_at(&scene, &bedroom, 0, 2.0, -0.05),
        lit_from_above(WALL_COLOR)
    );
    // Beyond the outer wall lies nothing either.
    assert_eq!(pixel_at(&scene, &bedroom, 0, -0.25, 2.0), config.background);

    let living = scene.render_region(1).unwrap();
    assert_eq!(
        pixel_at(&scene, &living, 1, 6.0, 2.0),
        lit_from_above(TABLE_COLOR)
    );
    assert_eq!(
        pixel_at(&scene, &living, 1, 7.0, 3.5),
        lit_from_above(LIVING_FLOOR_COLOR)
    );
}

#[test]
fn the_ceiling_is_never_seen() {
    let (floor, meshes) = two_room_floor(0.9);
    let views = render_region_views(&floor, &meshes, &ViewConfig::default()).unwrap();
    assert_eq!(views.len(), 2);
    let map = render_floor_map(&floor, &meshes, &ViewConfig::default()).unwrap();
    for img in views.iter().map(|(_, i)| i).chain([&map]) {
        assert!(
            img.pixels
                .chunks_exact(3)
                .all(|p| p != lit_from_above(CEILING_COLOR) && p != CEILING_COLOR),
            "a ceiling pixel is visible"
        );
    }
}

#[test]
fn a_view_is_framed_on_its_region_with_the_margin() {
    let (floor, meshes) = two_room_floor(0.9);
    let config = ViewConfig::default();
    let scene = TopDownScene::new(&floor, &meshes, &config).unwrap();
    let f = scene.region_frame(0).unwrap();
    // Footprint x 0 to 3.95, y 0 to 4: a square of 4 m plus two 0.3 m margins, centred on it.
    let side = 4.0 + 2.0 * config.margin_m;
    assert!((f.m_per_px * 224.0 - side).abs() < 1e-9);
    assert!((f.x_min_m - (1.975 - 0.5 * side)).abs() < 1e-9);
    assert!((f.y_max_m - (2.0 + 0.5 * side)).abs() < 1e-9);
    // The footprint's corners fall inside the image, the margin's worth of pixels from the edge
    // on the longer side (y): 0.3 m at 4.6 m per 224 px is about 14.6 px.
    let (c0, r0) = f.world_to_pixel(0.0, 4.0).unwrap();
    let (c1, r1) = f.world_to_pixel(3.95, 0.0).unwrap();
    assert_eq!(r0, 14);
    assert_eq!(r1, 224 - 15);
    assert!(c0 > 14 && c1 < 224 - 14, "{c0} {c1}");
    // The region's view of region 1 is centred on region 1.
    let g = scene.region_frame(1).unwrap();
    let centre = g.pixel_to_world(112, 112);
    assert!((centre[0] - 6.025).abs() < 0.03 && (centre[1] - 2.0).abs() < 0.03);
}

#[test]
fn the_map_keeps_the_floor_aspect() {
    let (floor, meshes) = two_room_floor(0.9);
    let config = ViewConfig {
        map_size_px: 512,
        ..ViewConfig::default()
    };
    let map = render_floor_map(&floor, &meshes, &config).unwrap();
    // The floor spans x -0.1 to 8.1 and y -0.1 to 4.1, plus 0.5 m margins: 9.2 m by 5.2 m.
    assert_eq!(map.width, 512);
    assert_eq!(map.height, (5.2f64 / 9.2 * 512.0).round() as u32);
}

#[test]
fn output_is_byte_identical_across_runs_and_thread_counts() {
    let (floor, meshes) = two_room_floor(0.9);
    let config = ViewConfig::default();
    let render = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            render_region_views(&floor, &meshes, &config)
                .unwrap()
                .into_iter()
                .map(|(i, img)| (i, img.to_png().unwrap()))
                .collect::<Vec<_>>()
        })
    };
    let one = render(1);
    assert_eq!(one, render(1));
    assert_eq!(one, render(3));
    assert_eq!(one.iter().map(|(i, _)| *i).collect::<Vec<_>>(), [0, 1]);
}

#[test]
fn a_view_can_be_written_and_read_back_as_png() {
    let (floor, meshes) = two_room_floor(0.9);
    let views = render_region_views(&floor, &meshes, &ViewConfig::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bedroom.png");
    views[0].1.write_png(&path).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (224, 224));
    assert_eq!(&buf[..info.buffer_size()], &views[0].1.pixels[..]);
}
