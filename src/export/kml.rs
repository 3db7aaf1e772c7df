//! KML 2.2 through `quick-xml`'s writer (escaping by construction): a Document with one Placemark
//! LineString per track, `altitudeMode` `absolute` (heights above the ellipsoid, as KML's
//! altitudes are meant against sea level: the difference, the geoid height, is at most about
//! 100 m), and one Placemark Point per mark.

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesText, Event};

use super::{Mark, Track};

fn coordinates(points: impl Iterator<Item = super::Geodetic>) -> String {
    points.map(|g| format!("{},{},{}", g.longitude, g.latitude, g.altitude)).collect::<Vec<_>>().join(" ")
}

/// The KML text of `tracks` and `marks`, the document named `title`.
pub fn write(title: &str, tracks: &[Track], marks: &[Mark]) -> Vec<u8> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 1);
    let result: std::io::Result<()> = (|| {
        w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
        w.create_element("kml")
            .with_attribute(("xmlns", "http://www.opengis.net/kml/2.2"))
            .write_inner_content(|w| {
                w.create_element("Document").write_inner_content(|w| {
                    w.create_element("name").write_text_content(BytesText::new(title))?;
                    for track in tracks {
                        let line = coordinates(track.points.iter().filter_map(|p| p.geodetic));
                        let description =
                            format!("{:.3} m{}", track.length, if track.optimal { " (optimal)" } else { "" });
                        w.create_element("Placemark").write_inner_content(|w| {
                            w.create_element("name").write_text_content(BytesText::new(&track.name))?;
                            w.create_element("description")
                                .write_text_content(BytesText::new(&description))?;
                            w.create_element("LineString").write_inner_content(|w| {
                                w.create_element("altitudeMode")
                                    .write_text_content(BytesText::new("absolute"))?;
                                w.create_element("coordinates").write_text_content(BytesText::new(&line))?;
                                Ok(())
                            })?;
                            Ok(())
                        })?;
                    }
                    for mark in marks {
                        w.create_element("Placemark").write_inner_content(|w| {
                            w.create_element("name").write_text_content(BytesText::new(&mark.name))?;
                            w.create_element("Point").write_inner_content(|w| {
                                w.create_element("altitudeMode")
                                    .write_text_content(BytesText::new("absolute"))?;
                                let at = coordinates(std::iter::once(mark.geodetic));
                                w.create_element("coordinates").write_text_content(BytesText::new(&at))?;
                                Ok(())
                            })?;
                            Ok(())
                        })?;
                    }
                    Ok(())
                })?;
                Ok(())
            })?;
        Ok(())
    })();
    result.expect("writing XML to a Vec cannot fail");
    w.into_inner()
}
