//! Domain result -> response DTO.

use super::dto::{
    ArcDto, ArcKindDto, CandidateDto, CandidateId, PlanResponse, SampleDto, StraightDto, TurnRadiusDto,
    VerificationDto,
};
use super::validate::PlanInput;
use crate::path::sample;
use crate::solver::{Arc, ArcKind, Candidate, CscType, Plan};

impl From<CscType> for CandidateId {
    fn from(k: CscType) -> Self {
        match k {
            CscType::Csc1 => Self::Csc1,
            CscType::Csc2 => Self::Csc2,
            CscType::Csc3 => Self::Csc3,
            CscType::Csc4 => Self::Csc4,
        }
    }
}

impl From<ArcKind> for ArcKindDto {
    fn from(k: ArcKind) -> Self {
        match k {
            ArcKind::Short => Self::Short,
            ArcKind::Long => Self::Long,
        }
    }
}

impl From<&Arc> for ArcDto {
    fn from(a: &Arc) -> Self {
        Self {
            center: a.center.into(),
            radius: a.radius,
            axis: a.axis.into_inner().into(),
            angle: a.angle,
            inclination: a.inclination,
            start: a.start.into(),
            end: a.end.into(),
            length: a.length,
        }
    }
}

/// The response for `plan` of `input`.
pub fn plan_response(input: &PlanInput, plan: &Plan) -> PlanResponse {
    let problem = &input.problem;
    let candidates = plan
        .candidates
        .iter()
        .map(|c| {
            let kind = c.kind();
            let mut dto = CandidateDto::bare(kind.into(), kind.initial().into(), kind.final_().into());
            match c {
                Candidate::Found(path) => {
                    dto.found = true;
                    dto.length = Some(path.length);
                    dto.initial_turn = Some((&path.initial).into());
                    dto.straight = Some(StraightDto {
                        start: path.straight.start.into(),
                        end: path.straight.end.into(),
                        direction: path.straight.direction.into_inner().into(),
                        length: path.straight.length,
                    });
                    dto.final_turn = Some((&path.final_arc).into());
                    dto.samples = input.sample_step.map(|step| {
                        sample(path, problem, step)
                            .into_iter()
                            .map(|p| SampleDto {
                                s: p.s,
                                position: p.position.into(),
                                direction: p.direction.into(),
                            })
                            .collect()
                    });
                    dto.verification = Some(VerificationDto {
                        position_error: path.verification.position_error,
                        direction_error: path.verification.direction_error,
                        radius_error: path.verification.radius_error,
                        length_error: path.verification.length_error,
                    });
                }
                Candidate::NotFound(_, reason) => dto.reason = Some(reason.to_string()),
            }
            dto
        })
        .collect();
    PlanResponse {
        optimal: plan.optimal.map(Into::into),
        distance: problem.distance(),
        min_distance: problem.min_distance(),
        turn_radius: TurnRadiusDto {
            horizontal: problem.vehicle().horizontal_radius(),
            vertical: problem.vehicle().vertical_radius(),
        },
        candidates,
    }
}
