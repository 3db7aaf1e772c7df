//! The `/v1/plan` response body, written directly.
//!
//! The response is about 150 numbers under about 150 fixed keys. Through serde, every key goes
//! through the string escaper and every piece is a separate small write; that cost about two thirds
//! as much as solving (73 000 instructions per response, against 114 000 for the solver, measured
//! with `examples/request_profile.rs` under callgrind). This writer copies the keys as literals,
//! formats the numbers with the same formatter as serde_json (`zmij`), and copies the text of the
//! points that recur (start, goal and tangent points) instead of formatting them again: about
//! 33 000 instructions. Its output is the same bytes as `serde_json::to_vec` of the DTOs, which
//! stay the schema's source and derive `Serialize`; the tests compare the two byte for byte.

use super::dto::{
    ArcDto, ArcKindDto, CandidateDto, CandidateId, PlanResponse, SampleDto, StraightDto, TurnRadiusDto, Vec3,
    VerificationDto,
};

/// A JSON text being written into a byte buffer.
struct Out {
    buf: Vec<u8>,
    /// For each [`Point`], the bits of the last one written and where its text is in `buf`.
    points: [Option<([u64; 3], usize, usize)>; 4],
}

/// The points that recur in a plan response: the start and goal positions begin and end every
/// candidate, and each tangent point ends one piece and starts the next. Together they are a
/// third of a response's numbers, and formatting numbers is most of the writer's cost.
#[derive(Clone, Copy)]
enum Point {
    Start = 0,
    P1 = 1,
    P2 = 2,
    Goal = 3,
}

impl Out {
    fn with_capacity(capacity: usize) -> Self {
        Self { buf: Vec::with_capacity(capacity), points: [None; 4] }
    }

    #[inline]
    fn raw(&mut self, s: &str) {
        self.buf.extend_from_slice(s.as_bytes());
    }

    /// As serde_json: the shortest representation that reads back exactly; `null` if not finite.
    #[inline]
    fn number(&mut self, v: f64) {
        if v.is_finite() {
            self.raw(zmij::Buffer::new().format_finite(v));
        } else {
            self.raw("null");
        }
    }

    #[inline]
    fn vec3(&mut self, v: &Vec3) {
        self.raw("[");
        self.number(v.0[0]);
        self.raw(",");
        self.number(v.0[1]);
        self.raw(",");
        self.number(v.0[2]);
        self.raw("]");
    }

    /// A point that may recur: copied from its last text when it has the same bits.
    #[inline]
    fn point(&mut self, v: &Vec3, which: Point) {
        let bits = v.0.map(f64::to_bits);
        if let Some((last, start, end)) = self.points[which as usize]
            && last == bits
        {
            self.buf.extend_from_within(start..end);
            return;
        }
        let start = self.buf.len();
        self.vec3(v);
        self.points[which as usize] = Some((bits, start, self.buf.len()));
    }

    /// A string of unknown content, escaped by serde_json itself.
    fn string(&mut self, s: &str) {
        serde_json::to_writer(&mut self.buf, s).expect("writing to a Vec cannot fail");
    }
}

impl PlanResponse {
    /// The JSON text of this response: the same bytes as `serde_json::to_vec(self)`, written
    /// without serde's per-key escaping.
    pub fn to_json(&self) -> Vec<u8> {
        // `all_roots` responses are rare and several times larger: serde writes them.
        if self.candidates.iter().any(|c| c.roots.is_some()) {
            return serde_json::to_vec(self).expect("a response serialises");
        }
        let samples: usize = self.candidates.iter().filter_map(|c| c.samples.as_ref().map(Vec::len)).sum();
        let mut out = Out::with_capacity(6 * 1024 + samples * 200);
        out.raw("{\"optimal\":");
        match self.optimal {
            Some(id) => candidate_id(&mut out, id),
            None => out.raw("null"),
        }
        if let Some(reason) = &self.reason {
            out.raw(",\"reason\":");
            out.string(reason);
        }
        out.raw(",\"distance\":");
        out.number(self.distance);
        out.raw(",\"min_distance\":");
        out.number(self.min_distance);
        out.raw(",\"turn_radius\":");
        turn_radius(&mut out, &self.turn_radius);
        out.raw(",\"candidates\":[");
        for (i, c) in self.candidates.iter().enumerate() {
            if i > 0 {
                out.raw(",");
            }
            candidate(&mut out, c);
        }
        out.raw("]}");
        out.buf
    }
}

fn candidate_id(out: &mut Out, id: CandidateId) {
    out.raw(match id {
        CandidateId::Csc1 => "\"CSC1\"",
        CandidateId::Csc2 => "\"CSC2\"",
        CandidateId::Csc3 => "\"CSC3\"",
        CandidateId::Csc4 => "\"CSC4\"",
    });
}

fn arc_kind(out: &mut Out, kind: ArcKindDto) {
    out.raw(match kind {
        ArcKindDto::Short => "\"short\"",
        ArcKindDto::Long => "\"long\"",
    });
}

fn turn_radius(out: &mut Out, r: &TurnRadiusDto) {
    out.raw("{\"horizontal\":");
    out.number(r.horizontal);
    out.raw(",\"vertical\":");
    out.number(r.vertical);
    out.raw("}");
}

/// Fields in declaration order; `None` fields are left out, as `skip_serializing_if` does.
fn candidate(out: &mut Out, c: &CandidateDto) {
    out.raw("{\"id\":");
    candidate_id(out, c.id);
    out.raw(",\"initial_arc\":");
    arc_kind(out, c.initial_arc);
    out.raw(",\"final_arc\":");
    arc_kind(out, c.final_arc);
    out.raw(if c.found { ",\"found\":true" } else { ",\"found\":false" });
    if let Some(length) = c.length {
        out.raw(",\"length\":");
        out.number(length);
    }
    if let Some(climb) = &c.climb_angle {
        out.raw(",\"climb_angle\":{\"min\":");
        out.number(climb.min);
        out.raw(",\"max\":");
        out.number(climb.max);
        out.raw("}");
    }
    if let Some(altitude) = &c.altitude {
        out.raw(",\"altitude\":{\"min\":");
        out.number(altitude.min);
        out.raw(",\"max\":");
        out.number(altitude.max);
        out.raw("}");
    }
    if let Some(duration) = c.duration {
        out.raw(",\"duration\":");
        out.number(duration);
    }
    if let Some(within) = c.within_limits {
        out.raw(if within { ",\"within_limits\":true" } else { ",\"within_limits\":false" });
    }
    if let Some(g) = &c.virtual_goal {
        out.raw(",\"virtual_goal\":");
        out.vec3(g);
    }
    if let Some(a) = &c.initial_turn {
        out.raw(",\"initial_turn\":");
        arc(out, a, Point::Start, Point::P1);
    }
    if let Some(s) = &c.straight {
        out.raw(",\"straight\":");
        straight(out, s);
    }
    if let Some(a) = &c.final_turn {
        out.raw(",\"final_turn\":");
        arc(out, a, Point::P2, Point::Goal);
    }
    if let Some(samples) = &c.samples {
        out.raw(",\"samples\":[");
        for (i, s) in samples.iter().enumerate() {
            if i > 0 {
                out.raw(",");
            }
            sample(out, s);
        }
        out.raw("]");
    }
    if let Some(v) = &c.verification {
        out.raw(",\"verification\":");
        verification(out, v);
    }
    if let Some(reason) = &c.reason {
        out.raw(",\"reason\":");
        out.string(reason);
    }
    out.raw("}");
}

fn arc(out: &mut Out, a: &ArcDto, start: Point, end: Point) {
    out.raw("{\"center\":");
    out.vec3(&a.center);
    out.raw(",\"radius\":");
    out.number(a.radius);
    out.raw(",\"axis\":");
    out.vec3(&a.axis);
    out.raw(",\"angle\":");
    out.number(a.angle);
    out.raw(",\"inclination\":");
    out.number(a.inclination);
    out.raw(",\"start\":");
    out.point(&a.start, start);
    out.raw(",\"end\":");
    out.point(&a.end, end);
    out.raw(",\"length\":");
    out.number(a.length);
    out.raw("}");
}

fn straight(out: &mut Out, s: &StraightDto) {
    out.raw("{\"start\":");
    out.point(&s.start, Point::P1);
    out.raw(",\"end\":");
    out.point(&s.end, Point::P2);
    out.raw(",\"direction\":");
    out.vec3(&s.direction);
    out.raw(",\"length\":");
    out.number(s.length);
    out.raw("}");
}

fn sample(out: &mut Out, s: &SampleDto) {
    out.raw("{\"s\":");
    out.number(s.s);
    if let Some(t) = s.t {
        out.raw(",\"t\":");
        out.number(t);
    }
    out.raw(",\"position\":");
    out.vec3(&s.position);
    out.raw(",\"direction\":");
    out.vec3(&s.direction);
    if let Some(g) = &s.ground_velocity {
        out.raw(",\"ground_velocity\":");
        out.vec3(g);
    }
    out.raw(",\"climb_angle\":");
    out.number(s.climb_angle);
    if let Some(g) = &s.geodetic {
        out.raw(",\"geodetic\":");
        out.vec3(&Vec3(*g));
    }
    out.raw("}");
}

fn verification(out: &mut Out, v: &VerificationDto) {
    out.raw("{\"position_error\":");
    out.number(v.position_error);
    out.raw(",\"direction_error\":");
    out.number(v.direction_error);
    out.raw(",\"radius_error\":");
    out.number(v.radius_error);
    out.raw(",\"length_error\":");
    out.number(v.length_error);
    if let Some(e) = v.ground_position_error {
        out.raw(",\"ground_position_error\":");
        out.number(e);
    }
    out.raw("}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::dto::{AltitudeRangeDto, ClimbRangeDto};

    fn arc_dto(seed: f64) -> ArcDto {
        ArcDto {
            center: Vec3([seed, -seed * 1e-300, 1.0 / 3.0]),
            radius: 114.56429216,
            axis: Vec3([0.0, -0.0, 1.0]),
            angle: std::f64::consts::TAU,
            inclination: 1e21,
            start: Vec3([1e-7, 123456789.0, -5e-324]),
            end: Vec3([f64::MAX, f64::MIN_POSITIVE, 0.1 + 0.2]),
            length: 2.5,
        }
    }

    fn found(id: CandidateId, samples: Option<Vec<SampleDto>>) -> CandidateDto {
        CandidateDto {
            id,
            initial_arc: ArcKindDto::Short,
            final_arc: ArcKindDto::Long,
            found: true,
            length: Some(742.1491),
            climb_angle: Some(ClimbRangeDto { min: -0.25, max: std::f64::consts::FRAC_PI_2 }),
            altitude: (!matches!(id, CandidateId::Csc3))
                .then_some(AltitudeRangeDto { min: -183.6, max: 1e-300 }),
            duration: (!matches!(id, CandidateId::Csc2)).then_some(49.47660463089537),
            within_limits: match id {
                CandidateId::Csc1 => Some(true),
                CandidateId::Csc4 => Some(false),
                _ => None,
            },
            virtual_goal: matches!(id, CandidateId::Csc2).then_some(Vec3([66.219955302937, 400.0, 500.0])),
            initial_turn: Some(arc_dto(1.5)),
            straight: Some(StraightDto {
                start: Vec3([1.0, 2.0, 3.0]),
                end: Vec3([-1.0, 1e100, 7.25]),
                direction: Vec3([0.6, 0.8, 0.0]),
                length: 0.0,
            }),
            final_turn: Some(arc_dto(-2.0)),
            samples,
            verification: Some(VerificationDto {
                position_error: 1.1368683772161603e-13,
                direction_error: 0.0,
                radius_error: 2.842170943040401e-14,
                length_error: 1.1368683772161603e-13,
                ground_position_error: (!matches!(id, CandidateId::Csc4)).then_some(5.684341886080802e-14),
            }),
            roots: None,
            reason: None,
        }
    }

    fn not_found(id: CandidateId, reason: &str) -> CandidateDto {
        CandidateDto {
            reason: Some(reason.into()),
            ..CandidateDto::bare(id, ArcKindDto::Long, ArcKindDto::Short)
        }
    }

    fn assert_same_as_serde(response: &PlanResponse, what: &str) {
        let ours = response.to_json();
        let serde = serde_json::to_vec(response).unwrap();
        assert!(
            ours == serde,
            "{what}: the direct writer differs from serde_json\n ours: {}\nserde: {}",
            String::from_utf8_lossy(&ours),
            String::from_utf8_lossy(&serde)
        );
    }

    #[test]
    fn every_field_and_option_is_written_as_serde_writes_it() {
        let samples = (0..3)
            .map(|i| SampleDto {
                s: f64::from(i) * 0.1,
                t: (i != 1).then(|| f64::from(i) / 15.0),
                position: Vec3([f64::from(i), 1e-9, -1e9]),
                direction: Vec3([1.0, 0.0, -0.0]),
                ground_velocity: (i == 1).then_some(Vec3([15.0, -0.0, 2.5e-8])),
                climb_angle: -0.0,
                geodetic: (i == 2).then_some([47.397742, 8.545594, 488.00000000000006]),
            })
            .collect();
        let response = PlanResponse {
            optimal: Some(CandidateId::Csc3),
            reason: None,
            distance: 787.4007874011811,
            min_distance: 458.2571686,
            turn_radius: TurnRadiusDto { horizontal: 34.3, vertical: 114.56429216 },
            candidates: vec![
                found(CandidateId::Csc1, Some(samples)),
                found(CandidateId::Csc2, Some(Vec::new())),
                not_found(CandidateId::Csc3, "no \"root\" \\ found\n\t\u{1} \u{e9}\u{1F6E9}"),
                found(CandidateId::Csc4, None),
            ],
        };
        assert_same_as_serde(&response, "all options");
    }

    #[test]
    fn a_repeated_point_is_copied_only_when_its_bits_are_equal() {
        // The start point of every candidate is remembered; -0.0 and 0.0 compare equal as numbers
        // but are different text.
        let mut candidates: Vec<CandidateDto> =
            [CandidateId::Csc1, CandidateId::Csc2, CandidateId::Csc3, CandidateId::Csc4]
                .into_iter()
                .map(|id| found(id, None))
                .collect();
        for (c, x) in candidates.iter_mut().zip([0.0, -0.0, -0.0, 0.0]) {
            c.initial_turn.as_mut().unwrap().start = Vec3([x, 1.0, 2.0]);
        }
        let response = PlanResponse {
            optimal: Some(CandidateId::Csc1),
            reason: None,
            distance: 1.0,
            min_distance: 0.5,
            turn_radius: TurnRadiusDto { horizontal: 1.0, vertical: 2.0 },
            candidates,
        };
        assert_same_as_serde(&response, "signed zeros");
        let text = String::from_utf8(response.to_json()).unwrap();
        assert_eq!(text.matches("\"start\":[-0.0,1.0,2.0]").count(), 2, "{text}");
    }

    #[test]
    fn nothing_found_and_non_finite_numbers_are_written_as_serde_writes_them() {
        let response = PlanResponse {
            optimal: None,
            reason: Some("no \"candidate\"\n".into()),
            distance: f64::NAN,
            min_distance: f64::INFINITY,
            turn_radius: TurnRadiusDto { horizontal: f64::NEG_INFINITY, vertical: 1.0 },
            candidates: [CandidateId::Csc1, CandidateId::Csc2, CandidateId::Csc3, CandidateId::Csc4]
                .into_iter()
                .map(|id| not_found(id, ""))
                .collect(),
        };
        assert_same_as_serde(&response, "nothing found");
        assert_same_as_serde(&PlanResponse { candidates: Vec::new(), ..response }, "no candidates");
    }
}
