//! The serde shapes of an occupant file: strings with units, unknown keys rejected.

use serde::Deserialize;
use toml::Spanned;

use crate::input::diagnostics::SpannedQuantity as Q;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct OccupantFile {
    pub(super) name: Option<String>,
    pub(super) description: Option<String>,
    pub(super) offsets: Spanned<Vec<Q>>,
    pub(super) torso: Spanned<Vec<Spanned<TorsoFile>>>,
    pub(super) head: Spanned<HeadFile>,
    pub(super) neck: OccupantNeckFile,
    pub(super) joints: Option<JointsFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TorsoFile {
    pub(super) mass: Q,
    pub(super) ixx: Q,
    pub(super) iyy: Q,
    pub(super) izz: Q,
    pub(super) length: Q,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct HeadFile {
    pub(super) mass: Q,
    pub(super) ixx: Q,
    pub(super) iyy: Q,
    pub(super) izz: Q,
    pub(super) r: Q,
    pub(super) d: Q,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct OccupantNeckFile {
    pub(super) l_eq: Q,
    pub(super) spring: Option<KelvinFile>,
    pub(super) muscle: Option<NeckMuscleFile>,
}

/// Declares the serde shape of a law whose table ends in the six polynomial
/// coefficients `k1..k3` (spring) and `c1..c3` (damper), after its own fields. serde's
/// `flatten` would share them but cannot be combined with `deny_unknown_fields`, which
/// every shape keeps so that a misspelt key is an error.
macro_rules! with_coefficients {
    ($name:ident { $($field:ident: $ty:ty),* $(,)? }) => {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        pub(super) struct $name {
            $(pub(super) $field: $ty,)*
            pub(super) k1: Option<Q>,
            pub(super) k2: Option<Q>,
            pub(super) k3: Option<Q>,
            pub(super) c1: Option<Q>,
            pub(super) c2: Option<Q>,
            pub(super) c3: Option<Q>,
        }
    };
}

with_coefficients!(KelvinFile {});
with_coefficients!(BendingStopFile {
    front: Q,
    back: Q,
    side: Q,
});
with_coefficients!(TwistStopFile { angle: Q });

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MuscleFile {
    pub(super) a1: Q,
    pub(super) a2: Q,
    pub(super) a3: Q,
    pub(super) m_max: Option<Q>,
    pub(super) level: Option<Q>,
    pub(super) reaction_time: Option<Q>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct NeckMuscleFile {
    pub(super) a1: Q,
    pub(super) a2: Q,
    pub(super) a3: Q,
    pub(super) f_max: Option<Q>,
    pub(super) level: Option<Q>,
    pub(super) reaction_time: Option<Q>,
    pub(super) tension_only: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BendingFile {
    pub(super) stop: Option<BendingStopFile>,
    pub(super) elastic: Option<KelvinFile>,
    pub(super) muscle: Option<MuscleFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TwistFile {
    pub(super) stop: Option<TwistStopFile>,
    pub(super) elastic: Option<KelvinFile>,
    pub(super) muscle: Option<MuscleFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TorsoJointFile {
    pub(super) bending: Option<BendingFile>,
    pub(super) twist: Option<TwistFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct JointsFile {
    pub(super) ramp: Option<Q>,
    pub(super) nt: Option<BendingFile>,
    pub(super) nh: Option<BendingFile>,
    pub(super) ht: Option<TwistFile>,
    pub(super) torso: Option<Spanned<Vec<TorsoJointFile>>>,
    pub(super) tables: Option<Vec<Spanned<TableFile>>>,
}

/// `[[joints.tables]]`: `joint`, `law` (stop_bending, stop_twist, elastic_bending,
/// elastic_twist, neck_length with `deformation` and `moment`; or
/// stop_bending_headings with `headings`, `onset`, `deformation` and `moments`, one
/// row per heading).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TableFile {
    pub(super) joint: Spanned<String>,
    pub(super) law: Spanned<String>,
    pub(super) deformation: Vec<Q>,
    pub(super) moment: Option<Vec<Q>>,
    pub(super) headings: Option<Vec<Q>>,
    pub(super) onset: Option<Vec<Q>>,
    pub(super) moments: Option<Vec<Vec<Q>>>,
}

/// The coefficient keys of a stop's Kelvin law, k1..k3 and c1..c3.
type StopCoefficients<'f> = ([&'f Option<Q>; 3], [&'f Option<Q>; 3]);

/// Both stop shapes carry the same six coefficient keys.
macro_rules! stop_coefficients {
    ($($file:ty),*) => {$(
        impl $file {
            pub(super) fn coefficients(&self) -> StopCoefficients<'_> {
                ([&self.k1, &self.k2, &self.k3], [&self.c1, &self.c2, &self.c3])
            }
        }
    )*};
}

stop_coefficients!(BendingStopFile, TwistStopFile);
