//! What a generated dataset holds: per-house counts, the histogram of regions per level and
//! of room labels, and a report beside Matterport3D's published figures.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::labels::LABEL_MIX;
use crate::mesh::RegionMesh;
use crate::model::House;
use crate::taxonomy::RegionLabel;

/// The buckets of the regions-per-level histogram: `(lo, hi)` inclusive, the last open.
pub const LEVEL_BUCKETS: [(usize, usize); 9] = [
    (1, 10),
    (11, 20),
    (21, 30),
    (31, 40),
    (41, 50),
    (51, 60),
    (61, 70),
    (71, 80),
    (81, usize::MAX),
];

/// Matterport3D's published figures, for comparison.
const MP3D_HOUSES: usize = 90;
const MP3D_ROOMS: usize = 2056;
const MP3D_FLOORS: usize = 189;
const PAPER_TEST_FLOORS: usize = 43;
const PAPER_TEST_ROOMS: usize = 1504;

/// What one house holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HouseSummary {
    /// The scan id.
    pub scan_id: String,
    /// Regions on each level, by level index.
    pub regions_per_level: Vec<usize>,
    /// Objects.
    pub objects: usize,
    /// Mesh triangles over all regions (0 when the meshes were not counted).
    pub triangles: usize,
    /// Regions of each label.
    pub labels: BTreeMap<RegionLabel, usize>,
}

impl HouseSummary {
    /// Counts a house (and its meshes, when given).
    pub fn new(house: &House, meshes: Option<&BTreeMap<usize, RegionMesh>>) -> HouseSummary {
        let mut per_level: BTreeMap<usize, usize> =
            house.levels.iter().map(|l| (l.index, 0)).collect();
        let mut labels = BTreeMap::new();
        for r in &house.regions {
            *per_level.entry(r.level).or_default() += 1;
            *labels.entry(r.label).or_default() += 1;
        }
        HouseSummary {
            scan_id: house.scan_id.clone(),
            regions_per_level: per_level.into_values().collect(),
            objects: house.objects.len(),
            triangles: meshes.map_or(0, |m| m.values().map(|m| m.faces.len()).sum()),
            labels,
        }
    }
}

/// What a dataset holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetSummary {
    /// The seed it was generated with.
    pub seed: u64,
    /// Each house, in index order.
    pub houses: Vec<HouseSummary>,
}

impl DatasetSummary {
    /// Levels (floors) over all houses.
    pub fn floors(&self) -> usize {
        self.houses.iter().map(|h| h.regions_per_level.len()).sum()
    }

    /// Regions (rooms) over all houses.
    pub fn regions(&self) -> usize {
        self.houses
            .iter()
            .map(|h| h.regions_per_level.iter().sum::<usize>())
            .sum()
    }

    /// Objects over all houses.
    pub fn objects(&self) -> usize {
        self.houses.iter().map(|h| h.objects).sum()
    }

    /// Mesh triangles over all houses.
    pub fn triangles(&self) -> usize {
        self.houses.iter().map(|h| h.triangles).sum()
    }

    /// The number of levels in each of [`LEVEL_BUCKETS`].
    pub fn level_histogram(&self) -> [usize; 9] {
        let mut h = [0; 9];
        for n in self.houses.iter().flat_map(|h| &h.regions_per_level) {
            if let Some(b) = LEVEL_BUCKETS
                .iter()
                .position(|&(lo, hi)| *n >= lo && *n <= hi)
            {
                h[b] += 1;
            }
        }
        h
    }

    /// Regions of each label over all houses.
    pub fn label_histogram(&self) -> BTreeMap<RegionLabel, usize> {
        let mut h = BTreeMap::new();
        for (l, n) in self.houses.iter().flat_map(|h| &h.labels) {
            *h.entry(*l).or_default() += n;
        }
        h
    }

    /// A one-line summary: houses, floors, regions, objects, triangles.
    pub fn headline(&self) -> String {
        format!(
            "{} houses, {} floors, {} regions, {} objects, {} triangles",
            self.houses.len(),
            self.floors(),
            self.regions(),
            self.objects(),
            self.triangles()
        )
    }

    /// The histogram of regions per level and of room labels, beside Matterport3D's figures.
    pub fn report(&self) -> String {
        let mut s = String::new();
        let floors = self.floors();
        let regions = self.regions();
        let per_level: Vec<usize> = self
            .houses
            .iter()
            .flat_map(|h| h.regions_per_level.iter().copied())
            .collect();
        let max = per_level.iter().copied().max().unwrap_or(0);
        let min = per_level.iter().copied().min().unwrap_or(0);
        let mean = if floors > 0 {
            regions as f64 / floors as f64
        } else {
            0.0
        };
        let _ = writeln!(s, "generated: {}", self.headline());
        let _ = writeln!(
            s,
            "Matterport3D: {MP3D_HOUSES} houses, {MP3D_FLOORS} single-floor scenes, \
             {MP3D_ROOMS} rooms, up to about 80 regions on a level"
        );
        let _ = writeln!(
            s,
            "paper test split: {PAPER_TEST_FLOORS} floors, {PAPER_TEST_ROOMS} rooms \
             ({:.1} a floor); here {PAPER_TEST_FLOORS} floors hold about {:.0} rooms",
            PAPER_TEST_ROOMS as f64 / PAPER_TEST_FLOORS as f64,
            mean * PAPER_TEST_FLOORS as f64
        );
        let _ = writeln!(s, "regions per level: mean {mean:.1}, min {min}, max {max}");
        let hist = self.level_histogram();
        let top = hist.iter().copied().max().unwrap_or(0).max(1);
        for (&(lo, hi), n) in LEVEL_BUCKETS.iter().zip(hist) {
            let name = if hi == usize::MAX {
                format!(">{}", lo - 1)
            } else {
                format!("{lo}-{hi}")
            };
            let bar = "#".repeat((n * 40).div_ceil(top));
            let _ = writeln!(s, "  {name:>6} {n:5}  {bar}");
        }
        let _ = writeln!(
            s,
            "room labels (share of regions; Matterport3D's approximate mix):"
        );
        let labels = self.label_histogram();
        let mut rows: Vec<(RegionLabel, usize)> = labels.into_iter().collect();
        rows.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        for (l, n) in rows {
            let share = if regions > 0 {
                100.0 * n as f64 / regions as f64
            } else {
                0.0
            };
            let mp3d = LABEL_MIX.iter().find(|m| m.0 == l).map_or(0.0, |m| m.1);
            let _ = writeln!(
                s,
                "  {} {:<28} {n:6}  {share:5.1}%   ({mp3d:4.1}%)",
                l.code(),
                l.name()
            );
        }
        s
    }
}
