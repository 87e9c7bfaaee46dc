//! A floor's room views, rendered from its region meshes: what a scorer ranks.

use std::collections::BTreeMap;

use scenes::Floor;
use sim::ViewConfig;

use super::{FloorViews, RoomView, ScorerError};

/// Renders the top-down view of every region of `floor` (in region order) with `config`. The
/// floor must have been loaded from a scan folder, so that its region meshes can be read.
pub fn render_floor_views(floor: &Floor, config: &ViewConfig) -> Result<FloorViews, ScorerError> {
    let key = format!("{}/level{}", floor.scan_id, floor.level.index);
    let mut meshes = BTreeMap::new();
    for r in &floor.regions {
        let mesh = floor
            .region_mesh(r.index)
            .map_err(|source| ScorerError::Mesh {
                floor: key.clone(),
                source,
            })?;
        meshes.insert(r.index, mesh);
    }
    let views =
        sim::render_region_views(floor, &meshes, config).map_err(|source| ScorerError::Render {
            floor: key.clone(),
            source,
        })?;
    Ok(FloorViews {
        key,
        rooms: views
            .into_iter()
            .map(|(region, image)| RoomView { region, image })
            .collect(),
    })
}
