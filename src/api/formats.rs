//! `?format=`: a plan or a route written by one of the export writers instead of as JSON.
//!
//! This is glue: it turns the domain result into [`Track`]s (the samples when `sample_step` was
//! given, otherwise poses at the request's chord tolerance), adds WGS-84 coordinates with the
//! request's origin, and hands them to the writer. Mission files (`qgc`, `wpl`) get the poses at
//! the chord tolerance, since autopilots fly straight lines between waypoints, and are held to the
//! service's item limit.

use super::error::ApiError;
use super::response::no_optimal_reason;
use super::validate::{ExportInput, PlanInput, RouteInput};
use crate::export::{self, Format, Mark, Track, TrackPoint, to_geodetic};
use crate::mission::Route;
use crate::model::{Origin, Problem, Wind};
use crate::path::{
    PathPose, mission_poses, mission_poses_in_wind, optimal_within_drifting, over_ground, sample,
};
use crate::solver::wind::Arrival;
use crate::solver::{CscPath, Plan};

/// The format a query string asks for: `format=<name>`, JSON when absent.
///
/// # Errors
/// [`ApiError::UnknownFormat`] for a name that is not one of [`Format::ALL`].
pub fn format_of(query: Option<&str>) -> Result<Format, ApiError> {
    let asked = query
        .into_iter()
        .flat_map(|q| q.split('&'))
        .filter_map(|pair| pair.split_once('=').or(Some((pair, ""))))
        .find(|(key, _)| *key == "format")
        .map(|(_, value)| value);
    match asked {
        None => Ok(Format::Json),
        Some(name) => {
            Format::from_name(name).ok_or_else(|| ApiError::UnknownFormat(name.chars().take(32).collect()))
        }
    }
}

/// The origin a geodetic format needs.
fn origin_for(format: Format, export: &ExportInput) -> Result<Option<Origin>, ApiError> {
    match export.origin {
        None if format.geodetic() => Err(ApiError::field(
            "/origin",
            format!(
                "format `{}` is in WGS-84 coordinates: give the local frame's origin as {{latitude, longitude, \
                 altitude}}",
                name(format)
            ),
        )),
        origin => Ok(origin),
    }
}

fn name(format: Format) -> &'static str {
    Format::ALL.iter().find(|(f, _)| *f == format).map_or("?", |(_, n)| n)
}

/// Points along `path` (planned for `problem`: in a wind, the air path's own) for a line: the
/// samples, or the poses at the chord tolerance; in a `wind`, over the ground, the chord tolerance
/// held on the ground track.
fn line_poses(
    path: &CscPath,
    problem: &Problem,
    step: Option<f64>,
    tolerance: f64,
    wind: Option<&Wind>,
) -> Vec<PathPose> {
    match (step, wind) {
        (Some(step), None) => sample(path, problem, step),
        (Some(step), Some(w)) => over_ground(sample(path, problem, step), w),
        (None, None) => mission_poses(path, problem, tolerance),
        (None, Some(w)) => mission_poses_in_wind(path, problem, tolerance, w),
    }
}

fn track_point(pose: PathPose, airspeed: Option<f64>, origin: Option<&Origin>) -> TrackPoint {
    TrackPoint {
        pose,
        t: airspeed.map(|va| pose.s / va),
        geodetic: origin.map(|o| to_geodetic(o, &pose.position)),
    }
}

/// The mission file of `poses` (local), held to `max_items`.
fn mission_file(
    format: Format,
    origin: &Origin,
    poses: &[PathPose],
    airspeed: f64,
    max_items: usize,
) -> Result<Vec<u8>, ApiError> {
    if poses.len() > max_items {
        return Err(ApiError::field(
            "/chord_tolerance",
            format!(
                "the mission would have {} waypoints, more than the limit of {max_items} that autopilots hold; \
                 raise chord_tolerance",
                poses.len()
            ),
        ));
    }
    let waypoints: Vec<_> = poses.iter().map(|p| to_geodetic(origin, &p.position)).collect();
    Ok(match format {
        Format::Qgc => export::qgc::write(origin, &waypoints, airspeed, 0.0),
        _ => export::wpl::write(origin, &waypoints, 0.0),
    })
}

/// `plan` of `input` in `format` (not JSON).
///
/// # Errors
/// 422s for a geodetic format without an origin, a mission without an optimal path, or a mission
/// over `max_items` waypoints.
pub fn plan_export(
    format: Format,
    input: &PlanInput,
    plan: &Plan,
    arrivals: &[Option<Arrival>; 4],
    max_items: usize,
) -> Result<Vec<u8>, ApiError> {
    let origin = origin_for(format, &input.export)?;
    let problem = &input.problem;
    let tolerance = input.export.chord_tolerance;
    let drift = input.wind.map_or(0.0, |w| w.velocity().z / w.airspeed());
    let optimal = optimal_within_drifting(plan, &input.limits, drift);
    // In a wind, each path's own problem is to its virtual goal, and its poses are over the ground.
    let poses = |path: &CscPath, step: Option<f64>| {
        let arrival = arrivals[path.kind.index()];
        let air = arrival.map_or(*problem, |a| a.air_problem(problem));
        line_poses(path, &air, step, tolerance, input.wind.as_ref().filter(|_| arrival.is_some()))
    };
    if format.mission() {
        let Some(path) = optimal.and_then(|k| plan.path(k)) else {
            return Err(ApiError::field("", format!("no path to fly: {}", no_optimal_reason(plan))));
        };
        let origin = origin.expect("checked: mission formats are geodetic");
        let airspeed = input.airspeed.unwrap_or(problem.vehicle().airspeed());
        return mission_file(format, &origin, &poses(path, None), airspeed, max_items);
    }
    let tracks: Vec<Track> = plan
        .candidates
        .iter()
        .filter_map(|c| c.path())
        .map(|path| Track {
            name: path.kind.id().to_owned(),
            length: path.length,
            optimal: Some(path.kind) == optimal,
            points: poses(path, input.sample_step)
                .into_iter()
                .map(|p| track_point(p, input.airspeed, origin.as_ref()))
                .collect(),
        })
        .collect();
    Ok(write_lines(format, "csc3d plan", &tracks, &[]))
}

/// `route` of `input` in `format` (not JSON).
///
/// # Errors
/// 422s for a geodetic format without an origin, or a mission over `max_items` waypoints.
pub fn route_export(
    format: Format,
    input: &RouteInput,
    route: &Route,
    max_items: usize,
) -> Result<Vec<u8>, ApiError> {
    let origin = origin_for(format, &input.export)?;
    let tolerance = input.export.chord_tolerance;
    // Each leg's poses, `s` from the route's start; a waypoint between two legs only once.
    let mut offset = 0.0;
    let mut legs: Vec<(String, Vec<PathPose>)> = Vec::new();
    for (i, leg) in route.legs.iter().enumerate() {
        let path = leg.path();
        let step = if format.mission() { None } else { input.sample_step };
        let wind = input.wind().filter(|_| leg.arrival().is_some());
        let mut poses = line_poses(path, &leg.air_problem(), step, tolerance, wind.as_ref());
        if i > 0 {
            poses.remove(0);
        }
        legs.push((
            path.kind.id().to_owned(),
            poses.into_iter().map(|p| PathPose { s: p.s + offset, ..p }).collect(),
        ));
        offset += path.length;
    }
    if format.mission() {
        let origin = origin.expect("checked: mission formats are geodetic");
        let airspeed = input.airspeed.unwrap_or(input.mission.vehicle().airspeed());
        let poses: Vec<PathPose> = legs.into_iter().flat_map(|(_, p)| p).collect();
        return mission_file(format, &origin, &poses, airspeed, max_items);
    }
    let point = |p: PathPose| track_point(p, input.airspeed, origin.as_ref());
    let tracks: Vec<Track> = if format == Format::Csv {
        // One track per leg, named by the candidate it flies.
        legs.into_iter()
            .zip(&route.legs)
            .map(|((name, poses), leg)| Track {
                name,
                length: leg.path().length,
                optimal: true,
                points: poses.into_iter().map(point).collect(),
            })
            .collect()
    } else {
        vec![Track {
            name: "route".into(),
            length: route.length,
            optimal: true,
            points: legs.into_iter().flat_map(|(_, p)| p).map(point).collect(),
        }]
    };
    let marks: Vec<Mark> = match origin {
        Some(o) => input
            .mission
            .waypoints()
            .iter()
            .enumerate()
            .map(|(i, w)| Mark { name: format!("waypoint {i}"), geodetic: to_geodetic(&o, &w.position) })
            .collect(),
        None => Vec::new(),
    };
    Ok(write_lines(format, "csc3d route", &tracks, &marks))
}

fn write_lines(format: Format, title: &str, tracks: &[Track], marks: &[Mark]) -> Vec<u8> {
    match format {
        Format::GeoJson => export::geojson::write(tracks, marks),
        Format::Kml => export::kml::write(title, tracks, marks),
        _ => export::csv::write(tracks),
    }
}
