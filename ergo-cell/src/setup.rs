//! The worker's models for one side: what observe and decide share.

use ergo_core::body::Side;
use ergo_core::body::anthropometry::Anthropometry;
use ergo_core::body::model::BodyModel;
use ergo_core::decide::optimal_posture::sagittal::SagittalWorkstation;
use ergo_core::decide::optimal_posture::{CapacityTerm, PartBox, Problem};
use ergo_core::observe::load::Tool;
use ergo_core::observe::sesc::Sesc;
use ergo_core::{Error, Real};

use crate::io::BODY_JOINTS as J;

/// The sagittal workstation of one operating side (its body, SESC, arm,
/// muscles, `M_max`, bounds and seeds) with the cell's tool, part box and
/// capacity threshold.
#[derive(Clone, Debug)]
pub(crate) struct SideSetup<T: Real> {
    workstation: SagittalWorkstation<T>,
    tool: Tool<T>,
    part_box: PartBox<T>,
    threshold: T,
    shoulder_y: T,
}

impl<T: Real> SideSetup<T> {
    pub(crate) fn new(
        a: &Anthropometry<T>,
        side: Side,
        tool: Tool<T>,
        part_box: PartBox<T>,
        threshold: T,
    ) -> Result<Self, Error> {
        Ok(Self {
            workstation: SagittalWorkstation::new(a, side)?,
            tool,
            part_box,
            threshold,
            shoulder_y: side.sign::<T>() * a.shoulder_half_spacing,
        })
    }

    /// The sagittal body of this side.
    pub(crate) fn model(&self) -> &BodyModel<T, J> {
        &self.workstation.model
    }

    /// Its SESC parameters.
    pub(crate) fn sesc(&self) -> &Sesc<T, J> {
        &self.workstation.sesc
    }

    /// The shoulder's lateral offset from the pelvis (m, world y when facing +x).
    pub(crate) fn shoulder_y(&self) -> T {
        self.shoulder_y
    }

    /// The posture problem of kim2021 §3.1 for this side, with the cell's
    /// capacity threshold.
    pub(crate) fn problem(&self) -> Problem<'_, T, J> {
        let mut p = self.workstation.problem(self.tool, self.part_box);
        if let Some(c) = &mut p.capacity {
            c.term = CapacityTerm::AtLeast(self.threshold);
        }
        p
    }
}
