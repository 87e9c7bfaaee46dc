//! Fuzzes the `.house` parser: any input gives a house file or an error, never a panic; a
//! parsed file converts to a house and writes text that parses back to the same records.

#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use scenes::house::HouseFile;

fuzz_target!(|data: &[u8]| {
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
});
