//! A QGC WPL 110 waypoint file, as MAVProxy, Mission Planner and QGroundControl read it: the line
//! `QGC WPL 110`, then one tab-separated line per item (`index, current, frame, command, p1..p4,
//! latitude, longitude, altitude, autocontinue`), line 0 the origin as home (frame 0, absolute),
//! then the waypoints as `NAV_WAYPOINT` in frame 3 (altitude relative to home). The lines are
//! written by the `csv` crate with a tab delimiter.

use super::Geodetic;
use super::qgc::{FRAME_RELATIVE_ALT, NAV_WAYPOINT};
use crate::model::Origin;

/// Frame 0, `MAV_FRAME_GLOBAL`: altitude above mean sea level, as the home line is written.
const FRAME_GLOBAL: u8 = 0;

/// One WPL line: index, current, frame, command, p1..p4, latitude, longitude, altitude,
/// autocontinue.
fn record(index: usize, current: bool, frame: u8, acceptance: f64, at: [f64; 3]) -> [String; 12] {
    [
        index.to_string(),
        u8::from(current).to_string(),
        frame.to_string(),
        NAV_WAYPOINT.to_string(),
        "0".into(),
        acceptance.to_string(),
        "0".into(),
        "0".into(),
        at[0].to_string(),
        at[1].to_string(),
        at[2].to_string(),
        "1".into(),
    ]
}

/// The waypoint file flying `waypoints` from `origin`; each waypoint's acceptance radius is
/// `acceptance` metres.
pub fn write(origin: &Origin, waypoints: &[Geodetic], acceptance: f64) -> Vec<u8> {
    let mut out = b"QGC WPL 110\n".to_vec();
    {
        let mut w = csv::WriterBuilder::new().delimiter(b'\t').has_headers(false).from_writer(&mut out);
        let home = [origin.latitude(), origin.longitude(), origin.altitude()];
        let mut records = vec![record(0, true, FRAME_GLOBAL, 0.0, home)];
        records.extend(waypoints.iter().enumerate().map(|(i, g)| {
            let at = [g.latitude, g.longitude, g.altitude - origin.altitude()];
            record(i + 1, false, FRAME_RELATIVE_ALT, acceptance, at)
        }));
        for r in &records {
            w.write_record(r).expect("writing to a Vec cannot fail");
        }
        w.flush().expect("writing to a Vec cannot fail");
    }
    out
}
