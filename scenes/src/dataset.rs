//! A folder of Matterport3D scans, in the official layout or as the download unzips it.
//!
//! Official: `<root>/<scan>/house_segmentations/<scan>.house` and
//! `<root>/<scan>/region_segmentations/region<k>.ply`. Unzipped download: the same one folder
//! deeper, `<root>/<scan>/<scan>/house_segmentations/...`. A root that is itself one scan
//! folder is accepted too. Opening a dataset only lists the scans; houses are parsed when
//! asked for and meshes only when a floor's [`Floor::region_mesh`] is called.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::house::HouseFile;
use crate::mesh::RegionMesh;
use crate::model::{Floor, House};
use crate::ply::{PlyEncoding, region_mesh_file_name, write_region_mesh_to};
use crate::warning::Loaded;

/// The folder under a scan holding its `.house` file.
pub const HOUSE_DIR: &str = "house_segmentations";
/// The folder under a scan holding its region meshes.
pub const REGION_DIR: &str = "region_segmentations";

/// One scan of a dataset and where its files are.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct ScanInfo {
    /// The scan id (the folder name, or the `.house` file's stem).
    pub id: String,
    /// The folder holding `house_segmentations/` and `region_segmentations/`.
    pub dir: PathBuf,
    /// The `.house` file.
    pub house_path: PathBuf,
    /// The `region_segmentations/` folder (it may not exist).
    pub region_dir: PathBuf,
}

/// One floor of a dataset: a scan and one of its levels.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FloorId {
    /// The scan id.
    pub scan_id: String,
    /// The level index.
    pub level: usize,
}

impl fmt::Display for FloorId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/level{}", self.scan_id, self.level)
    }
}

/// The scans found under a root folder, sorted by id.
#[derive(Debug, Clone)]
pub struct Dataset {
    root: PathBuf,
    scans: Vec<ScanInfo>,
}

fn is_dir(p: &Path) -> bool {
    p.is_dir()
}

fn file_name(p: &Path) -> Option<&str> {
    p.file_name().and_then(|n| n.to_str())
}

/// The scan whose folder is `dir`, if `dir` is one: `dir/house_segmentations/<name>.house`
/// with `<name>` the folder name, else the only `.house` file in `dir/house_segmentations`.
fn scan_in(dir: &Path) -> Option<ScanInfo> {
    let house_dir = dir.join(HOUSE_DIR);
    if !is_dir(&house_dir) {
        return None;
    }
    let named = file_name(dir).map(|n| (n.to_owned(), house_dir.join(format!("{n}.house"))));
    let (id, house_path) = match named {
        Some((id, path)) if path.is_file() => (id, path),
        _ => {
            let mut houses: Vec<PathBuf> = std::fs::read_dir(&house_dir)
                .ok()?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "house"))
                .collect();
            if houses.len() != 1 {
                return None;
            }
            let path = houses.pop()?;
            (path.file_stem()?.to_str()?.to_owned(), path)
        }
    };
    Some(ScanInfo {
        id,
        dir: dir.to_path_buf(),
        house_path,
        region_dir: dir.join(REGION_DIR),
    })
}

/// The scan at `dir` in either layout: `dir` itself, or `dir/<name>` as the download unzips.
fn scan_at(dir: &Path) -> Option<ScanInfo> {
    scan_in(dir).or_else(|| file_name(dir).and_then(|n| scan_in(&dir.join(n))))
}

impl Dataset {
    /// Finds the scans under `root` (or `root` itself when it is one scan folder).
    ///
    /// # Errors
    ///
    /// [`Error::Io`] when `root` cannot be listed, [`Error::NoScans`] when it holds no scan.
    pub fn open(root: impl AsRef<Path>) -> Result<Dataset, Error> {
        let root = root.as_ref().to_path_buf();
        if let Some(scan) = scan_at(&root) {
            return Ok(Dataset {
                root,
                scans: vec![scan],
            });
        }
        let entries = std::fs::read_dir(&root).map_err(|e| Error::io(&root, e))?;
        let mut by_id: BTreeMap<String, ScanInfo> = BTreeMap::new();
        let mut dirs: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| is_dir(p))
            // Hidden folders include the temporary ones `write_scan` fills before renaming.
            .filter(|p| file_name(p).is_some_and(|n| !n.starts_with('.')))
            .collect();
        dirs.sort();
        for d in dirs {
            if let Some(scan) = scan_at(&d) {
                by_id.entry(scan.id.clone()).or_insert(scan);
            }
        }
        if by_id.is_empty() {
            return Err(Error::NoScans { root });
        }
        Ok(Dataset {
            root,
            scans: by_id.into_values().collect(),
        })
    }

    /// The root folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The scans, sorted by id.
    pub fn scans(&self) -> &[ScanInfo] {
        &self.scans
    }

    /// The scan with this id.
    pub fn scan(&self, scan_id: &str) -> Option<&ScanInfo> {
        self.scans
            .binary_search_by(|s| s.id.as_str().cmp(scan_id))
            .ok()
            .and_then(|i| self.scans.get(i))
    }

    /// Reads and converts a scan's `.house` file. The house's `scan_id` is the scan's id and
    /// its `region_dir` the scan's `region_segmentations/` folder; no mesh is read. The
    /// warnings of [`Dataset::load_house_with_warnings`] are dropped.
    ///
    /// # Errors
    ///
    /// [`Error::UnknownScan`], and the errors of [`HouseFile::read`].
    pub fn load_house(&self, scan_id: &str) -> Result<House, Error> {
        Ok(self.load_house_with_warnings(scan_id)?.value)
    }

    /// [`Dataset::load_house`], with the warnings of what the `.house` file holds that the
    /// reader accepts but leaves out or fills in, in line order, naming the file's lines.
    ///
    /// # Errors
    ///
    /// The errors of [`Dataset::load_house`].
    pub fn load_house_with_warnings(&self, scan_id: &str) -> Result<Loaded<House>, Error> {
        let scan = self.scan(scan_id).ok_or_else(|| Error::UnknownScan {
            root: self.root.clone(),
            scan_id: scan_id.to_owned(),
        })?;
        let mut loaded = HouseFile::read_house(&scan.house_path)?;
        loaded.value.scan_id = scan.id.clone();
        loaded.value.region_dir = Some(scan.region_dir.clone());
        Ok(loaded)
    }

    /// Every floor of every scan, sorted: each level that holds at least one region.
    ///
    /// # Errors
    ///
    /// The first error of [`Dataset::load_house`].
    pub fn floors(&self) -> Result<Vec<FloorId>, Error> {
        let mut out = Vec::new();
        for scan in &self.scans {
            let house = self.load_house(&scan.id)?;
            for level in &house.levels {
                if house.regions.iter().any(|r| r.level == level.index) {
                    out.push(FloorId {
                        scan_id: scan.id.clone(),
                        level: level.index,
                    });
                }
            }
        }
        out.sort();
        Ok(out)
    }

    /// One floor of a scan (see [`House::floor`]). The warnings of
    /// [`Dataset::load_floor_with_warnings`] are dropped.
    ///
    /// # Errors
    ///
    /// The errors of [`Dataset::load_house`], and [`Error::NoSuchLevel`].
    pub fn load_floor(&self, id: &FloorId) -> Result<Floor, Error> {
        Ok(self.load_floor_with_warnings(id)?.value)
    }

    /// [`Dataset::load_floor`], with the warnings of the scan's `.house` file (all of them: a
    /// record left out may be on no floor).
    ///
    /// # Errors
    ///
    /// The errors of [`Dataset::load_floor`].
    pub fn load_floor_with_warnings(&self, id: &FloorId) -> Result<Loaded<Floor>, Error> {
        let Loaded {
            value: house,
            warnings,
        } = self.load_house_with_warnings(&id.scan_id)?;
        let floor = house.floor(id.level).ok_or_else(|| Error::NoSuchLevel {
            scan_id: id.scan_id.clone(),
            level: id.level,
        })?;
        Ok(Loaded::new(floor, warnings))
    }
}

/// Reads a `.house` file on its own. The scan id is the H record's name, or the file's stem
/// when the name is null; `region_dir` is the `region_segmentations/` folder beside the
/// file's `house_segmentations/` folder, when it exists. The warnings of
/// [`load_house_file_with_warnings`] are dropped.
///
/// # Errors
///
/// The errors of [`HouseFile::read`].
pub fn load_house_file(path: impl AsRef<Path>) -> Result<House, Error> {
    Ok(load_house_file_with_warnings(path)?.value)
}

/// [`load_house_file`], with the warnings of what the file holds that the reader accepts but
/// leaves out or fills in, in line order.
///
/// # Errors
///
/// The errors of [`HouseFile::read`].
pub fn load_house_file_with_warnings(path: impl AsRef<Path>) -> Result<Loaded<House>, Error> {
    let path = path.as_ref();
    let Loaded {
        value: mut house,
        warnings,
    } = HouseFile::read_house(path)?;
    if house.scan_id.is_empty() {
        house.scan_id = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default()
            .to_owned();
    }
    let region_dir = crate::fsutil::parent_dir(path)
        .parent()
        .map(|scan| scan.join(REGION_DIR))
        .filter(|d| d.is_dir());
    house.region_dir = region_dir;
    Ok(Loaded::new(house, warnings))
}

/// Whether a scan id can name a folder of a dataset.
fn valid_scan_id(id: &str) -> bool {
    !id.is_empty()
        && !id.starts_with('.')
        && !id
            .chars()
            .any(|c| c == '/' || c == '\\' || c.is_whitespace() || c.is_control())
}

/// Writes a scan in the official layout under `root`: `<root>/<scan_id>/house_segmentations/
/// <scan_id>.house` and `<root>/<scan_id>/region_segmentations/region<k>.ply` (binary) for
/// each entry `k` of `meshes`. The scan is written into a temporary folder beside its final
/// place and renamed into place when complete, replacing an earlier scan of the same id.
/// Returns the scan folder.
///
/// # Errors
///
/// [`Error::InvalidScanId`] when the id cannot name a folder, [`Error::Ply`] when a mesh face
/// refers to a missing vertex, [`Error::Io`] when writing fails.
pub fn write_scan(
    root: &Path,
    house: &House,
    meshes: &BTreeMap<usize, RegionMesh>,
) -> Result<PathBuf, Error> {
    write_scan_with_files(root, house, meshes, &[])
}

/// [`write_scan`], with extra files `(name, bytes)` at the top of the scan folder (a sidecar
/// such as the synthetic annotations), written before the folder is renamed into place, so
/// that a scan never appears without them.
///
/// # Errors
///
/// As [`write_scan`]; [`Error::Io`] also for an extra file.
pub fn write_scan_with_files(
    root: &Path,
    house: &House,
    meshes: &BTreeMap<usize, RegionMesh>,
    files: &[(&str, &[u8])],
) -> Result<PathBuf, Error> {
    let id = house.scan_id.as_str();
    if !valid_scan_id(id) {
        return Err(Error::InvalidScanId {
            scan_id: id.to_owned(),
        });
    }
    std::fs::create_dir_all(root).map_err(|e| Error::io(root, e))?;
    let target = root.join(id);
    let tmp = atomicio::PendingDir::new(&target).map_err(crate::fsutil::atomic_error)?;

    let house_dir = tmp.path().join(HOUSE_DIR);
    let region_dir = tmp.path().join(REGION_DIR);
    for d in [&house_dir, &region_dir] {
        std::fs::create_dir(d).map_err(|e| Error::io(d, e))?;
    }
    let house_path = house_dir.join(format!("{id}.house"));
    std::fs::write(&house_path, HouseFile::from_house(house).write())
        .map_err(|e| Error::io(&house_path, e))?;
    for (&k, mesh) in meshes {
        let path = region_dir.join(region_mesh_file_name(k));
        let mut bytes = Vec::new();
        write_region_mesh_to(&mut bytes, mesh, PlyEncoding::BinaryLittleEndian, &path)?;
        std::fs::write(&path, bytes).map_err(|e| Error::io(&path, e))?;
    }
    for (name, bytes) in files {
        let path = tmp.path().join(name);
        std::fs::write(&path, bytes).map_err(|e| Error::io(&path, e))?;
    }
    // Dropped on an error above, the temporary folder is removed and an earlier scan stays.
    tmp.persist().map_err(crate::fsutil::atomic_error)?;
    Ok(target)
}
