//! CSV through the `csv` crate: one row per point, `candidate,s,t,x,y,z,dx,dy,dz,climb_angle`, and
//! `latitude,longitude,altitude` too when the points have geodetic coordinates. `t` is empty
//! without a known airspeed.

use super::Track;

/// The CSV text of `tracks`.
pub fn write(tracks: &[Track]) -> Vec<u8> {
    let geodetic = tracks.iter().flat_map(|t| &t.points).all(|p| p.geodetic.is_some());
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["candidate", "s", "t", "x", "y", "z", "dx", "dy", "dz", "climb_angle"];
    if geodetic {
        header.extend(["latitude", "longitude", "altitude"]);
    }
    w.write_record(&header).expect("writing to a Vec cannot fail");
    for track in tracks {
        for p in &track.points {
            let (x, d) = (p.pose.position, p.pose.direction);
            let mut row = vec![
                track.name.clone(),
                p.pose.s.to_string(),
                p.t.map_or_else(String::new, |t| t.to_string()),
            ];
            row.extend([x.x, x.y, x.z, d.x, d.y, d.z, p.pose.climb_angle()].map(|v| v.to_string()));
            if let Some(g) = p.geodetic.filter(|_| geodetic) {
                row.extend([g.latitude, g.longitude, g.altitude].map(|v| v.to_string()));
            }
            w.write_record(&row).expect("writing to a Vec cannot fail");
        }
    }
    w.into_inner().expect("writing to a Vec cannot fail")
}
