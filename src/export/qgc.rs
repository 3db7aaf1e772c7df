//! A QGroundControl `.plan` file (fileType `Plan`, version 1), through serde: the mission's
//! waypoints as `SimpleItem`s of `MAV_CMD_NAV_WAYPOINT` (16) in frame 3
//! (`MAV_FRAME_GLOBAL_RELATIVE_ALT`: altitude relative to the home position), with the origin as
//! `plannedHomePosition`. Empty geofence and rally points, as QGC writes them.

use serde::Serialize;

use super::Geodetic;
use crate::model::Origin;

/// `MAV_CMD_NAV_WAYPOINT`.
pub const NAV_WAYPOINT: u16 = 16;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT`.
pub const FRAME_RELATIVE_ALT: u8 = 3;
/// QGC's `vehicleType` for a fixed wing (`MAV_TYPE_FIXED_WING`).
pub const FIXED_WING: u8 = 1;
/// QGC's `firmwareType` for a generic autopilot (`MAV_AUTOPILOT_GENERIC`): PX4 and ArduPilot
/// both load it.
pub const GENERIC_AUTOPILOT: u8 = 0;

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Plan {
    file_type: &'static str,
    version: u8,
    ground_station: &'static str,
    mission: Mission,
    geo_fence: Empty,
    rally_points: RallyPoints,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Mission {
    version: u8,
    firmware_type: u8,
    vehicle_type: u8,
    cruise_speed: f64,
    hover_speed: f64,
    planned_home_position: [f64; 3],
    items: Vec<Item>,
}

#[derive(Serialize)]
#[allow(non_snake_case)]
struct Item {
    #[serde(rename = "type")]
    kind: &'static str,
    autoContinue: bool,
    command: u16,
    doJumpId: usize,
    frame: u8,
    params: [Option<f64>; 7],
    Altitude: f64,
    AltitudeMode: u8,
    AMSLAltAboveTerrain: Option<f64>,
}

#[derive(Serialize)]
struct Empty {
    circles: [(); 0],
    polygons: [(); 0],
    version: u8,
}

#[derive(Serialize)]
struct RallyPoints {
    points: [(); 0],
    version: u8,
}

/// The plan file flying `waypoints` from `origin` (home) at `airspeed` m/s; each waypoint's
/// acceptance radius is `acceptance` metres.
pub fn write(origin: &Origin, waypoints: &[Geodetic], airspeed: f64, acceptance: f64) -> Vec<u8> {
    let items = waypoints
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let relative = g.altitude - origin.altitude();
            Item {
                kind: "SimpleItem",
                autoContinue: true,
                command: NAV_WAYPOINT,
                doJumpId: i + 1,
                frame: FRAME_RELATIVE_ALT,
                // hold time, acceptance radius, pass radius, yaw (NaN: unchanged, written null), lat, lon, alt
                params: [
                    Some(0.0),
                    Some(acceptance),
                    Some(0.0),
                    None,
                    Some(g.latitude),
                    Some(g.longitude),
                    Some(relative),
                ],
                Altitude: relative,
                AltitudeMode: 1,
                AMSLAltAboveTerrain: None,
            }
        })
        .collect();
    let plan = Plan {
        file_type: "Plan",
        version: 1,
        ground_station: "csc3d",
        mission: Mission {
            version: 2,
            firmware_type: GENERIC_AUTOPILOT,
            vehicle_type: FIXED_WING,
            cruise_speed: airspeed,
            hover_speed: airspeed,
            planned_home_position: [origin.latitude(), origin.longitude(), origin.altitude()],
            items,
        },
        geo_fence: Empty { circles: [], polygons: [], version: 2 },
        rally_points: RallyPoints { points: [], version: 2 },
    };
    serde_json::to_vec_pretty(&plan).expect("a plan serialises")
}
