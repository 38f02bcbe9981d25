//! How much of a filter, and where (issue 19): the animator's controls on
//! top of α.
//!
//! - Posture and dynamics strengths. A filter's per-frame delta `δ(t)` on a
//!   clip splits into its mean over the clip (the posture change `δ̄`) and
//!   the rest (the dynamics `δ(t) − δ̄`); the output is
//!   `q_out = q_in + α (s_p δ̄ + s_d (δ − δ̄))`. Both 1 gives `q_in + α δ`
//!   exactly (the same f64 bits as before the split: see
//!   [`Strengths::shaped`]).
//! - Body-part strengths: legs, spine and head, left arm, right arm, each
//!   multiplying its joints' deltas (0 masks the part: its joints keep the
//!   input's channels bit for bit).
//! - Foot contacts: [`ContactMode::Keep`] pins each foot where the input's
//!   was while it stood (`filter::contacts`, `filter::leg_ik`).
//!
//! Every control recombines deltas computed once per clip, so moving one
//! costs what an α move costs (no re-prediction).

use crate::filter::learn::{part_of, Part};
use crate::filter::FilterError;
use crate::motion::skeleton::Skeleton;
use serde::{Deserialize, Serialize};

/// The largest posture or dynamics strength accepted (and its negative the
/// smallest): past 3 the split parts exaggerate far beyond any style.
pub const MAX_SPLIT_STRENGTH: f64 = 3.0;
/// The largest body-part strength accepted (parts go from 0, masked, to 2).
pub const MAX_PART_STRENGTH: f64 = 2.0;

/// Posture (the clip's mean delta) and dynamics (the rest) strengths.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Strengths {
    pub posture: f64,
    pub dynamics: f64,
}

impl Default for Strengths {
    fn default() -> Self {
        Strengths {
            posture: 1.0,
            dynamics: 1.0,
        }
    }
}

impl Strengths {
    /// `s_p δ̄ + s_d (δ − δ̄)` for one dimension. Equal strengths take the
    /// product `s δ` instead, which at `s = 1` is `δ` itself: today's
    /// output to the bit (the split form rounds `δ̄ + (δ − δ̄)`).
    #[inline]
    pub fn shaped(&self, delta: f64, posture_delta: f64) -> f64 {
        if self.posture == self.dynamics {
            self.posture * delta
        } else {
            self.posture * posture_delta + self.dynamics * (delta - posture_delta)
        }
    }

    pub fn check(&self) -> Result<(), FilterError> {
        for (name, s) in [("posture", self.posture), ("dynamics", self.dynamics)] {
            if !(s.is_finite() && (-MAX_SPLIT_STRENGTH..=MAX_SPLIT_STRENGTH).contains(&s)) {
                return Err(FilterError::Param {
                    name,
                    reason: format!("{s} is outside [-{MAX_SPLIT_STRENGTH}, {MAX_SPLIT_STRENGTH}]"),
                });
            }
        }
        Ok(())
    }
}

/// The body parts an animator switches: the unified preset's GP parts
/// ([`crate::filter::learn::part_of`]) with the two legs as one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BodyRegion {
    Legs,
    /// The torso: pelvis tilt, spine, neck, head, and every joint the names
    /// do not place in a limb.
    SpineHead,
    LeftArm,
    RightArm,
}

impl BodyRegion {
    pub const ALL: [BodyRegion; 4] = [
        BodyRegion::Legs,
        BodyRegion::SpineHead,
        BodyRegion::LeftArm,
        BodyRegion::RightArm,
    ];

    /// The name `--parts` uses.
    pub fn name(self) -> &'static str {
        match self {
            BodyRegion::Legs => "legs",
            BodyRegion::SpineHead => "spine",
            BodyRegion::LeftArm => "left-arm",
            BodyRegion::RightArm => "right-arm",
        }
    }

    fn parse(name: &str) -> Option<BodyRegion> {
        match name.trim().to_ascii_lowercase().as_str() {
            "legs" | "leg" => Some(BodyRegion::Legs),
            "spine" | "spine-head" | "torso" | "head" => Some(BodyRegion::SpineHead),
            "left-arm" | "larm" => Some(BodyRegion::LeftArm),
            "right-arm" | "rarm" => Some(BodyRegion::RightArm),
            _ => None,
        }
    }

    fn of_part(part: Part) -> BodyRegion {
        match part {
            Part::Torso => BodyRegion::SpineHead,
            Part::LeftArm => BodyRegion::LeftArm,
            Part::RightArm => BodyRegion::RightArm,
            Part::LeftLeg | Part::RightLeg => BodyRegion::Legs,
        }
    }
}

/// The region of every joint of `skeleton`, indexed like its joints. Names
/// decide first ([`part_of`]: `Left`/`_L`/`L` sides, `Leg`/`Foot`/`Arm`/
/// `Hand` words); a joint the names leave in the torso below a limb joint
/// joins its parent's limb (an unnamed finger, a `Toe_End`), so a part is
/// a whole subtree wherever its root is named.
pub fn joint_regions(skeleton: &Skeleton) -> Vec<BodyRegion> {
    let mut regions: Vec<BodyRegion> = Vec::with_capacity(skeleton.joints.len());
    for (i, joint) in skeleton.joints.iter().enumerate() {
        let own = BodyRegion::of_part(part_of(&joint.name));
        let parent = joint.parent.filter(|&p| p < i).map(|p| regions[p]);
        regions.push(match parent {
            Some(p) if own == BodyRegion::SpineHead && p != BodyRegion::SpineHead => p,
            _ => own,
        });
    }
    regions
}

/// One strength per [`BodyRegion`]: 1 leaves the filter as it is, 0 masks
/// the part (its joints keep the input's channels), 2 doubles its deltas.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct PartStrengths {
    pub legs: f64,
    pub spine_head: f64,
    pub left_arm: f64,
    pub right_arm: f64,
}

impl Default for PartStrengths {
    fn default() -> Self {
        PartStrengths {
            legs: 1.0,
            spine_head: 1.0,
            left_arm: 1.0,
            right_arm: 1.0,
        }
    }
}

impl PartStrengths {
    pub fn get(&self, region: BodyRegion) -> f64 {
        match region {
            BodyRegion::Legs => self.legs,
            BodyRegion::SpineHead => self.spine_head,
            BodyRegion::LeftArm => self.left_arm,
            BodyRegion::RightArm => self.right_arm,
        }
    }

    pub fn set(&mut self, region: BodyRegion, strength: f64) {
        match region {
            BodyRegion::Legs => self.legs = strength,
            BodyRegion::SpineHead => self.spine_head = strength,
            BodyRegion::LeftArm => self.left_arm = strength,
            BodyRegion::RightArm => self.right_arm = strength,
        }
    }

    /// True when some part is masked (strength exactly 0).
    pub fn any_masked(&self) -> bool {
        BodyRegion::ALL.iter().any(|&r| self.get(r) == 0.0)
    }

    /// `--parts` text: comma-separated `PART=S`, PART one of `legs`,
    /// `spine` (also `spine-head`, `torso`, `head`), `left-arm`,
    /// `right-arm`, S a number in [0, 2] or `on` (1) / `off` (0). Parts not
    /// named keep 1. Unknown parts, bad numbers and duplicates are errors.
    pub fn parse(text: &str) -> Result<PartStrengths, FilterError> {
        let mut strengths = PartStrengths::default();
        for (region, strength) in PartStrengths::parse_named(text)? {
            strengths.set(region, strength);
        }
        Ok(strengths)
    }

    /// The parts `text` names (as [`PartStrengths::parse`] reads it), each
    /// with its checked strength, in the order given.
    pub fn parse_named(text: &str) -> Result<Vec<(BodyRegion, f64)>, FilterError> {
        let bad = |reason: String| FilterError::Param {
            name: "parts",
            reason,
        };
        let mut named = Vec::new();
        let mut seen = Vec::new();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| bad(format!("{item:?} is not PART=STRENGTH")))?;
            let region = BodyRegion::parse(name).ok_or_else(|| {
                bad(format!(
                    "unknown part {name:?} (legs, spine, left-arm, right-arm)"
                ))
            })?;
            if seen.contains(&region) {
                return Err(bad(format!("{} is given twice", region.name())));
            }
            seen.push(region);
            let strength = match value.trim().to_ascii_lowercase().as_str() {
                "on" => 1.0,
                "off" => 0.0,
                v => v
                    .parse::<f64>()
                    .map_err(|_| bad(format!("{name}: {value:?} is not a number, on or off")))?,
            };
            let mut one = PartStrengths::default();
            one.set(region, strength);
            one.check()?;
            named.push((region, strength));
        }
        Ok(named)
    }

    pub fn check(&self) -> Result<(), FilterError> {
        for region in BodyRegion::ALL {
            let s = self.get(region);
            if !(s.is_finite() && (0.0..=MAX_PART_STRENGTH).contains(&s)) {
                return Err(FilterError::Param {
                    name: "parts",
                    reason: format!("{}: {s} is outside [0, {MAX_PART_STRENGTH}]", region.name()),
                });
            }
        }
        Ok(())
    }
}

/// What happens to the feet while they stand.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum ContactMode {
    /// Leave the legs as the filter makes them (the core's default: every
    /// caller written before contacts gets the same output).
    #[default]
    Off,
    /// Keep each contact: the foot moves as the input's did while it
    /// stood (so it slides no more than the input's), placed where the
    /// filter puts it at the contact's middle (a turn about the up axis
    /// and a shift along the ground: the filter's stride and toe-out), by
    /// a two-bone leg IK blended in and out around each contact.
    Keep,
    /// Pin each foot exactly where the input's foot was during its
    /// contacts (the input's stride), by the same IK.
    Input,
}

impl ContactMode {
    pub fn parse(text: &str) -> Result<ContactMode, FilterError> {
        match text.trim().to_ascii_lowercase().as_str() {
            "keep" | "on" => Ok(ContactMode::Keep),
            "input" => Ok(ContactMode::Input),
            "off" => Ok(ContactMode::Off),
            other => Err(FilterError::Param {
                name: "contacts",
                reason: format!("{other:?} is not keep, input or off"),
            }),
        }
    }
}

/// Every control of this module together; the default is the plain filter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", default, deny_unknown_fields)]
pub struct Shaping {
    pub strengths: Strengths,
    pub parts: PartStrengths,
    pub contacts: ContactMode,
}

impl Shaping {
    pub fn check(&self) -> Result<(), FilterError> {
        self.strengths.check()?;
        self.parts.check()
    }

    /// A filter's stored strengths and parts (1 where absent), contacts off
    /// (each apply chooses its own): what an apply without a shaping uses.
    pub fn stored(strengths: Option<Strengths>, parts: Option<PartStrengths>) -> Shaping {
        Shaping {
            strengths: strengths.unwrap_or_default(),
            parts: parts.unwrap_or_default(),
            contacts: ContactMode::Off,
        }
    }

    /// True when the output is the plain `q_in + α δ` (no strength, mask
    /// or contact changes it).
    pub fn is_plain(&self) -> bool {
        *self == Shaping::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::demo::{demo_clip, DemoContent, DemoStyle};

    #[test]
    fn equal_strengths_of_one_give_the_delta_itself() {
        let s = Strengths::default();
        for (d, m) in [(0.1, 0.3), (-1e-17, 2.5), (0.7, 0.7), (1e300, -1e300)] {
            assert_eq!(s.shaped(d, m).to_bits(), d.to_bits());
        }
        // The split form: posture and dynamics add up to the delta.
        let split = Strengths {
            posture: 1.0,
            dynamics: 0.0,
        };
        let rest = Strengths {
            posture: 0.0,
            dynamics: 1.0,
        };
        let (d, m) = (0.37, 0.125);
        assert_eq!(split.shaped(d, m), m);
        assert_eq!(rest.shaped(d, m), d - m);
        assert!((split.shaped(d, m) + rest.shaped(d, m) - d).abs() < 1e-16);
    }

    #[test]
    fn parts_parse_and_reject_bad_text() {
        let p = PartStrengths::parse("legs=0, left-arm=0.5,spine=off,right-arm=on").unwrap();
        assert_eq!(
            p,
            PartStrengths {
                legs: 0.0,
                spine_head: 0.0,
                left_arm: 0.5,
                right_arm: 1.0
            }
        );
        assert!(p.any_masked());
        assert_eq!(PartStrengths::parse("").unwrap(), PartStrengths::default());
        for bad in [
            "legs",
            "tail=1",
            "legs=2.5",
            "legs=-1",
            "legs=x",
            "legs=1,legs=0",
        ] {
            let e = PartStrengths::parse(bad).unwrap_err();
            assert!(
                matches!(e, FilterError::Param { name: "parts", .. }),
                "{bad}: {e}"
            );
        }
        assert!(Strengths {
            posture: f64::NAN,
            dynamics: 1.0
        }
        .check()
        .is_err());
        assert_eq!(ContactMode::parse("keep").unwrap(), ContactMode::Keep);
        assert!(ContactMode::parse("maybe").is_err());
    }

    #[test]
    fn the_demo_skeleton_splits_into_the_four_regions() {
        let clip = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 1);
        let regions = joint_regions(&clip.skeleton);
        let name = |r: BodyRegion| -> Vec<&str> {
            clip.skeleton
                .joints
                .iter()
                .zip(&regions)
                .filter(|(_, &g)| g == r)
                .map(|(j, _)| j.name.as_str())
                .collect()
        };
        for region in BodyRegion::ALL {
            assert!(!name(region).is_empty(), "{region:?}: {regions:?}");
        }
        assert!(name(BodyRegion::Legs).iter().any(|n| n.contains("Foot")));
        assert!(name(BodyRegion::SpineHead).contains(&"Head"));
    }

    #[test]
    fn an_unnamed_joint_below_a_limb_joins_the_limb() {
        let mut skeleton = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 1).skeleton;
        let foot = skeleton
            .joints
            .iter()
            .position(|j| j.name.contains("Foot"))
            .unwrap();
        // Renaming the foot's children to nothing a name rule knows.
        for j in skeleton.joints.iter_mut() {
            if j.parent == Some(foot) {
                j.name = "Tip".into();
            }
        }
        let regions = joint_regions(&skeleton);
        for (i, j) in skeleton.joints.iter().enumerate() {
            if j.parent == Some(foot) {
                assert_eq!(regions[i], BodyRegion::Legs);
            }
        }
    }
}
