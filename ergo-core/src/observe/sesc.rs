//! The statically equivalent serial chain (SESC) of the whole-body CoM.
//!
//! kim2021 eq. 2 (kim2019 §"Ergonomics module"): `C_M = x0 + B(q) Φ`, where
//! `B(q) = [R_0 R_1 … R_N]` stacks the world rotations of the base and of
//! every link, and `Φ = [φ_0; φ_1; …; φ_N]` holds one constant vector per
//! link in that link's frame. For a tree with link masses `m_k`, link CoMs
//! `ℓ_k` and child joint offsets `d_c`,
//!
//! `φ_k = (m_k ℓ_k + Σ_{c child of k} M_c d_c) / M`,
//!
//! with `M_c` the mass of the subtree below joint `c` and `M` the total mass
//! (expand `Σ m_k c_k / M` along the tree). Φ can be computed from a body
//! model ([`Sesc::from_model`]) or identified from calibration poses
//! ([`crate::observe::identification`]).
//!
//! ```
//! use ergo_core::observe::load::Tool;
//! use ergo_core::body::kinematics::{Kinematics, Posture};
//! use ergo_core::body::Side;
//! use ergo_core::body::presets::sagittal;
//! use ergo_core::observe::sesc::Sesc;
//! # let a = ergo_core::body::anthropometry::Anthropometry::<f64>::de_leva(ergo_core::body::anthropometry::Sex::Male, 75.0, 1.8)?;
//! let model = sagittal::model(&a, Side::Right)?;
//! let kin = Kinematics::compute(&model, &Posture::zero())?;
//! let phi = Sesc::from_model(&model);
//! assert!((phi.com(&kin) - kin.com()).norm() < 1e-12);
//! // eq. 4: a 3.4 kg tool in the hand moves the CoM toward the hand.
//! let tool = Tool::new(3.4, nalgebra::Vector3::zeros())?;
//! let with_tool = phi.with_tool(&model, Side::Right, &tool)?;
//! let m = model.total_mass();
//! let expected = (kin.com() * m + kin.hand(Side::Right)? * 3.4) / (m + 3.4);
//! assert!((with_tool.com(&kin) - expected).norm() < 1e-12);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::Vector3;

use crate::Real;
use crate::body::Side;
use crate::body::kinematics::Kinematics;
use crate::body::model::{BodyModel, LinkId};
use crate::error::{Error, Input, finite_all};
use crate::observe::load::Tool;

/// SESC parameters Φ: one vector per link, in that link's frame (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sesc<T, const N: usize> {
    /// φ_0, for the base link.
    pub base: Vector3<T>,
    /// φ_k for the link moved by joint k − 1.
    pub links: [Vector3<T>; N],
}

impl<T: Real, const N: usize> Sesc<T, N> {
    /// Φ of a body model's mass distribution; [`Sesc::com`] then equals the
    /// model's mass-weighted CoM in every posture.
    pub fn from_model(model: &BodyModel<T, N>) -> Self {
        let total = model.total_mass();
        let base = model.base();
        let mut sesc = Self {
            base: base.com * base.mass,
            links: core::array::from_fn(|i| model.links()[i].com * model.links()[i].mass),
        };
        for (i, joint) in model.joints().iter().enumerate() {
            sesc.add(joint.parent, joint.origin * model.subtree_mass(i));
        }
        sesc.scaled(T::one() / total)
    }

    /// The vector of one link.
    pub fn vector(&self, link: LinkId) -> Option<&Vector3<T>> {
        match link {
            LinkId::Base => Some(&self.base),
            LinkId::Joint(i) => self.links.get(i),
        }
    }

    /// The vector of one link, mutably.
    pub fn vector_mut(&mut self, link: LinkId) -> Option<&mut Vector3<T>> {
        match link {
            LinkId::Base => Some(&mut self.base),
            LinkId::Joint(i) => self.links.get_mut(i),
        }
    }

    /// Adds `v` to the vector of `link` (a link of the model Φ was made for).
    fn add(&mut self, link: LinkId, v: Vector3<T>) {
        if let Some(phi) = self.vector_mut(link) {
            *phi += v;
        }
    }

    fn scaled(mut self, k: T) -> Self {
        self.base *= k;
        for v in &mut self.links {
            *v *= k;
        }
        self
    }

    /// Checks that every parameter is finite.
    pub fn validate(&self) -> Result<(), Error> {
        finite_all(&self.base, Input::SescParameters)?;
        for v in &self.links {
            finite_all(v, Input::SescParameters)?;
        }
        Ok(())
    }

    /// The whole-body CoM of kim2021 eq. 2: `C_M = x0 + Σ_k R_k φ_k`
    /// (evaluated as `x0 + R0 (φ_0 + Σ_k R0_k φ_k)` with the link rotations
    /// `R0_k` in Σ0).
    pub fn com(&self, kin: &Kinematics<'_, T, N>) -> Vector3<T> {
        let mut sum = self.base;
        for (i, phi) in self.links.iter().enumerate() {
            if let Some((r, _)) = kin.in_base(i) {
                sum += r * phi;
            }
        }
        kin.base_position() + kin.base_rotation() * sum
    }

    /// The tool-extended parameters Φ̄ of kim2021 eq. 4, for `tool` held in
    /// the hand on `side` of a body of total mass `M = model.total_mass()`:
    ///
    /// `φ̄_k = (M φ_k + m_e d_{k|next}) / (M + m_e)` for every link `k` of
    /// the branch from the base to the hand, where `d_{k|next}` runs from
    /// link k's frame to the next joint of the branch, and for the hand's
    /// link to the tool's CoM; `φ̄_k = M φ_k / (M + m_e)` elsewhere.
    pub fn with_tool(
        &self,
        model: &BodyModel<T, N>,
        side: Side,
        tool: &Tool<T>,
    ) -> Result<Self, Error> {
        self.validate()?;
        let hand = model.hand(side)?;
        let total = model.total_mass();
        let m_e = tool.mass();
        let mut out = self.scaled(total / (total + m_e));
        let share = m_e / (total + m_e);
        out.add(hand.link, (hand.grip + tool.com()) * share);
        for j in model.chain(hand.link) {
            out.add(model.joints()[j].parent, model.joints()[j].origin * share);
        }
        Ok(out)
    }
}
