//! `apply` and `evaluate --filter`'s shaping flags (issue 19): posture and
//! dynamics strengths, body-part strengths, foot contacts; and the skate
//! lines `evaluate` prints.

use anyhow::Result;
use clap::Args;
use stylefilter::filter::contacts::{Skate, SkateComparison};
use stylefilter::filter::{ContactMode, PartStrengths, Shaping, StyleFilter};

#[derive(Args, Clone, Debug)]
pub struct ShapingArgs {
    /// Strength of the filter's mean change over the clip (its posture
    /// part); default: the filter file's, else 1.
    #[arg(long)]
    pub posture: Option<f64>,
    /// Strength of the rest of the change (its dynamics part); default:
    /// the filter file's, else 1.
    #[arg(long)]
    pub dynamics: Option<f64>,
    /// Per body part strengths, e.g. `legs=0,left-arm=0.5`: parts legs,
    /// spine (spine and head), left-arm, right-arm; each 0..2, or on/off;
    /// parts not named keep the filter file's, else 1.
    #[arg(long, default_value = "")]
    pub parts: String,
    /// keep (the default, as in the page: each standing foot slides no
    /// more than the input's, in the filter's stride), input (pinned where
    /// the input's foot was) or off (the feet where the filter puts them).
    #[arg(long, default_value = "keep")]
    pub contacts: String,
}

impl ShapingArgs {
    /// The shaping these flags ask of `filter`.
    pub fn resolve(&self, filter: &StyleFilter) -> Result<Shaping> {
        let mut strengths = filter.default_strengths.unwrap_or_default();
        if let Some(p) = self.posture {
            strengths.posture = p;
        }
        if let Some(d) = self.dynamics {
            strengths.dynamics = d;
        }
        // Parts named here override the file's; the others keep its.
        let mut parts = filter.default_parts.unwrap_or_default();
        let named = PartStrengths::parse_named(&self.parts)?;
        for (region, strength) in named {
            parts.set(region, strength);
        }
        let shaping = Shaping {
            strengths,
            parts,
            contacts: ContactMode::parse(&self.contacts)?,
        };
        shaping.check()?;
        Ok(shaping)
    }
}

fn skate_text(s: &Skate) -> String {
    let ratio = s
        .per_root_travel
        .map_or("     -".to_string(), |r| format!("{r:>6.4}"));
    format!("{ratio} per root travel, {:.4} cm/frame", s.slide_per_frame)
}

/// `evaluate`'s skate lines: input and output over the input's contacts.
pub fn print_skate(skate: &SkateComparison) {
    println!(
        "foot skate over {} input contact frame pairs (file units: cm in dataset-1)",
        skate.input.contact_pairs
    );
    println!("  input  {}", skate_text(&skate.input));
    println!("  output {}", skate_text(&skate.output));
}
