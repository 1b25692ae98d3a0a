//! Which measures belong to which joint: the indices the laws act on, from the
//! kernel's joint-vector layout (a group per torso joint, then the neck) and the
//! order within each group that [`super::measure_names`] fixes.

use super::MeasureSet;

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

impl MeasureSet {
    /// The measures of each torso joint, from the top.
    pub fn torso_joints(&self) -> impl Iterator<Item = TorsoJointMeasures> + '_ {
        let torso = self.joints.iter().zip(&self.group_start);
        torso
            .filter(|(joint, _)| **joint != "neck")
            .map(|(&joint, &m)| TorsoJointMeasures {
                joint,
                bending: BendingMeasures {
                    r: m,
                    theta: m + 1,
                    s: m + 4,
                },
                twist: TwistMeasures {
                    psi: m + 2,
                    psi_el: m + 3,
                },
            })
    }

    /// The measures of the neck.
    pub fn neck(&self) -> NeckMeasures {
        let g = self
            .joints
            .iter()
            .position(|&joint| joint == "neck")
            .expect("every model has a neck");
        let m = self.group_start[g];
        NeckMeasures {
            length: m,
            nt: BendingMeasures {
                r: m + 1,
                theta: m + 2,
                s: m + 7,
            },
            nh: BendingMeasures {
                r: m + 3,
                theta: m + 4,
                s: m + 8,
            },
            ht: TwistMeasures {
                psi: m + 5,
                psi_el: m + 6,
            },
        }
    }
}
