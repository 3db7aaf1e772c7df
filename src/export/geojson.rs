//! RFC 7946 GeoJSON through the `geojson` crate: a FeatureCollection with one LineString Feature per
//! track (properties `id`, `length`, `optimal`) and one Point Feature per mark (`waypoint`),
//! positions `[longitude, latitude, altitude]`.

use geojson::{Feature, FeatureCollection, Geometry};

use super::{Mark, Track};

/// The GeoJSON text of `tracks` and `marks`; tracks' points must carry geodetic coordinates (the
/// caller checked that there is an origin).
pub fn write(tracks: &[Track], marks: &[Mark]) -> Vec<u8> {
    let lines = tracks.iter().map(|track| {
        let positions =
            track.points.iter().filter_map(|p| p.geodetic).map(|g| [g.longitude, g.latitude, g.altitude]);
        let mut feature = Feature::from(Geometry::new_line_string(positions));
        feature.set_property("id", track.name.clone());
        feature.set_property("length", track.length);
        feature.set_property("optimal", track.optimal);
        feature
    });
    let points = marks.iter().enumerate().map(|(i, mark)| {
        let g = mark.geodetic;
        let mut feature = Feature::from(Geometry::new_point([g.longitude, g.latitude, g.altitude]));
        feature.set_property("waypoint", i);
        feature.set_property("name", mark.name.clone());
        feature
    });
    serde_json::to_vec(&FeatureCollection::new(lines.chain(points).collect::<Vec<_>>()))
        .expect("a feature collection serialises")
}
