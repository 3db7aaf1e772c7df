//! Exports of planned paths: WGS-84 coordinates, and the files that ground stations, autopilots and
//! map tools read.
//!
//! Every writer takes domain [`Track`]s (poses along a path, with their geodetic coordinates when
//! the request gave an origin), never the HTTP DTOs, so that one writer serves `/v1/plan` and
//! `/v1/route` and a test can call it without HTTP. Structure and escaping come from well-kept
//! crates: `geojson` for GeoJSON, `quick-xml` for KML, `serde_json` for QGroundControl plans,
//! `csv` for CSV and the tab-separated WPL lines.

pub mod csv;
pub mod geodetic;
pub mod geojson;
pub mod kml;
pub mod qgc;
pub mod wpl;

use crate::path::PathPose;
pub use geodetic::{Geodetic, to_geodetic};

/// A point of a [`Track`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Where on the path, and the flight direction there.
    pub pose: PathPose,
    /// Seconds from the track's start, with a known airspeed.
    pub t: Option<f64>,
    /// WGS-84 coordinates, with an origin.
    pub geodetic: Option<Geodetic>,
}

/// One path to export.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// `CSC1`..`CSC4` for a plan's candidates, `route` for a route.
    pub name: String,
    /// Length, metres.
    pub length: f64,
    /// Whether this is the path to fly (the optimal candidate, or the route).
    pub optimal: bool,
    /// Points along it, in order.
    pub points: Vec<TrackPoint>,
}

/// A marked point: a route's waypoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// Its label.
    pub name: String,
    /// Its WGS-84 coordinates.
    pub geodetic: Geodetic,
}

/// The output formats of `?format=`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The JSON response (the default).
    Json,
    /// RFC 7946 GeoJSON.
    GeoJson,
    /// KML 2.2.
    Kml,
    /// A QGroundControl `.plan` file.
    Qgc,
    /// A QGC WPL 110 waypoint file.
    Wpl,
    /// CSV, one row per point.
    Csv,
}

impl Format {
    /// Every format, with its name in `?format=`.
    pub const ALL: [(Self, &'static str); 6] = [
        (Self::Json, "json"),
        (Self::GeoJson, "geojson"),
        (Self::Kml, "kml"),
        (Self::Qgc, "qgc"),
        (Self::Wpl, "wpl"),
        (Self::Csv, "csv"),
    ];

    /// The format named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(_, n)| *n == name).map(|(f, _)| *f)
    }

    /// The media type of its body.
    pub fn content_type(self) -> &'static str {
        match self {
            Self::Json | Self::Qgc => "application/json",
            Self::GeoJson => "application/geo+json",
            Self::Kml => "application/vnd.google-earth.kml+xml",
            Self::Wpl => "text/plain; charset=utf-8",
            Self::Csv => "text/csv; charset=utf-8",
        }
    }

    /// Whether it needs WGS-84 coordinates (an origin).
    pub fn geodetic(self) -> bool {
        matches!(self, Self::GeoJson | Self::Kml | Self::Qgc | Self::Wpl)
    }

    /// Whether it is a mission for an autopilot (waypoints at a chord tolerance, an item limit).
    pub fn mission(self) -> bool {
        matches!(self, Self::Qgc | Self::Wpl)
    }
}
