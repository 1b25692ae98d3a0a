//! Which measures belong to which joint: the indices the laws act on, read from the
//! law sites the generator emits with each kernel ([`KernelLayout::law_sites`]).
//!
//! [`KernelLayout::law_sites`]: crate::kernel::KernelLayout::law_sites

use super::MeasureSet;
use crate::kernel::LawSite;

/// The bending measures of one joint: the bending angle R, its heading Theta and the
/// elastic bending angle S (indices into [`MeasureSet::values`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BendingMeasures {
    /// R.
    pub r: usize,
    /// Theta.
    pub theta: usize,
    /// S.
    pub s: usize,
}

/// The twist measures of one joint: the relative twist and its elastic part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TwistMeasures {
    /// psi (relative).
    pub psi: usize,
    /// psi - psi(0), wrapped.
    pub psi_el: usize,
}

/// The measures of one torso joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TorsoJointMeasures {
    /// The joint's name in the kernel's layout (`joint_i`).
    pub joint: &'static str,
    /// R_i, Theta_i, S_i.
    pub bending: BendingMeasures,
    /// psi_{i+1} rel and el.
    pub twist: TwistMeasures,
}

/// The measures of the neck.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NeckMeasures {
    /// The neck length l.
    pub length: usize,
    /// N-T bending: R, Theta, S.
    pub nt: BendingMeasures,
    /// N-H bending: R', Theta', S'.
    pub nh: BendingMeasures,
    /// H-T twist psi^h.
    pub ht: TwistMeasures,
}

/// A site's measure of one role.
///
/// # Panics
/// If the site has no measure of that role (a kernel whose law sites do not match the
/// laws: a programming error).
fn role(site: &LawSite, what: &str, m: Option<usize>) -> usize {
    m.unwrap_or_else(|| panic!("law site `{}` has no {what} measure", site.name))
}

fn bending(site: &LawSite) -> BendingMeasures {
    BendingMeasures {
        r: role(site, "bending", site.bending),
        theta: role(site, "heading", site.heading),
        s: role(site, "elastic bending", site.elastic_bending),
    }
}

fn twist(site: &LawSite) -> TwistMeasures {
    TwistMeasures {
        psi: role(site, "twist", site.twist),
        psi_el: role(site, "elastic twist", site.elastic_twist),
    }
}

impl MeasureSet {
    fn site(&self, name: &str) -> &'static LawSite {
        self.layout
            .law_sites
            .iter()
            .find(|s| s.name == name)
            .unwrap_or_else(|| panic!("every model has the law site `{name}`"))
    }

    /// The measures of each torso joint, from the top: the law sites that both bend
    /// and twist.
    pub fn torso_joints(&self) -> impl Iterator<Item = TorsoJointMeasures> + '_ {
        self.layout
            .law_sites
            .iter()
            .filter(|s| s.bending.is_some() && s.twist.is_some())
            .map(|s| TorsoJointMeasures {
                joint: s.name,
                bending: bending(s),
                twist: twist(s),
            })
    }

    /// The measures of the neck: its length and its N-T, N-H and H-T sites.
    pub fn neck(&self) -> NeckMeasures {
        let neck = self.site("neck");
        NeckMeasures {
            length: role(neck, "length", neck.length),
            nt: bending(self.site("nt")),
            nh: bending(self.site("nh")),
            ht: twist(self.site("ht")),
        }
    }
}
