//! What the app page's share panel asks of the codec (issue 6, the browser
//! half): the links of a filter file and of a training job, what an opened
//! link holds in the shape the page lists, and fitting a clip with another
//! skeleton to a shared filter's joints. `src/web/share.rs` only converts
//! these to JS values, so every decision here is tested natively.

pub use super::joint_map::map_clip_joints;
use super::joint_map::{rename_for_filter, JointMapping};
use super::qr::qr_svg;
use super::recipe::{self, Recipe, RecipeClip, RecipeRole};
use super::{decode_link, filter_link, filter_qr_link, CodecError, Kind, ShareLink, Shared};
use crate::filter::file::{filter_file_bytes, read_filter_file};
use crate::filter::roles::{training_contents, Role};
use crate::filter::{Preset, StyleFilter};
use crate::motion::skeleton::{Channel, Joint};
use crate::motion::Clip;
use crate::Error;

/// Screen pixels per QR module: a version-40 code (177 modules + the quiet
/// zone) is 740 px, which a phone reads off a laptop screen.
pub const QR_MODULE_PX: usize = 4;

/// A link with its QR code when it fits one.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkShare {
    pub link: ShareLink,
    /// The QR code as an SVG document; `None` when the link is too long.
    pub qr_svg: Option<String>,
}

impl LinkShare {
    fn new(link: ShareLink) -> Result<LinkShare, CodecError> {
        let qr_svg = if link.fits_qr {
            Some(qr_svg(&link.link, QR_MODULE_PX)?)
        } else {
            None
        };
        Ok(LinkShare { link, qr_svg })
    }
}

/// The app's URL without query or fragment: a link opens the plain page
/// (the sender's test knobs such as `?gpCycles=` are not part of a filter).
pub fn app_origin(page_url: &str) -> &str {
    let end = page_url.find(['?', '#']).unwrap_or(page_url.len());
    &page_url[..end]
}

/// What the share panel offers for a filter: the exact link (bit for bit
/// the sender's filter) and, when the filter has one that fits, the
/// QR-sized compact link (within [`super::QR_FORM_MAX_RMS_DEG`] of it).
#[derive(Clone, Debug, PartialEq)]
pub struct FilterShare {
    pub exact: LinkShare,
    /// `None` when no QR form fits (no noise floor, e.g. the paper preset,
    /// or an origin too long for the compact payload).
    pub compact: Option<LinkShare>,
}

/// The `#f=` links of a filter file (the bytes the app and `stylefilter
/// train` write): the codec's exact form, with its QR code if it fits, and
/// the compact QR form when [`filter_qr_link`] gives one.
pub fn filter_file_share(
    file_name: &str,
    bytes: &[u8],
    page_url: &str,
) -> Result<FilterShare, Error> {
    let filter = read_filter_file(file_name, bytes)?;
    let origin = app_origin(page_url);
    let exact = LinkShare::new(filter_link(origin, &filter)?)?;
    // An exact link that already fits a QR code needs no lossy twin.
    let compact = if exact.link.fits_qr {
        None
    } else {
        filter_qr_link(origin, &filter)?
            .map(LinkShare::new)
            .transpose()?
    };
    Ok(FilterShare { exact, compact })
}

/// One training clip of a job, as the page knows it: where it was fetched
/// from and its role.
#[derive(Clone, Debug, PartialEq)]
pub struct JobClip {
    pub url: String,
    pub role: RecipeRole,
    /// The content the user set, if any.
    pub content: Option<String>,
}

/// The recipe of a training job whose clips all came from public URLs:
/// `clips` in the job's order (that order is part of training), contents
/// decided exactly as the Worker decides them ([`training_contents`]), so the
/// receiver's training sees what the sender's did.
pub fn job_recipe(
    attribute: &str,
    preset: Preset,
    gp_cycles: Option<usize>,
    clips: &[JobClip],
) -> Result<Recipe, CodecError> {
    let first = clips.first().ok_or_else(|| CodecError::Invalid {
        field: "recipe clips",
        reason: "the job has no clips".into(),
    })?;
    // The folder every clip URL shares: the recipe names paths below it.
    let mut base = match first.url.rfind('/') {
        Some(i) => first.url[..=i].to_string(),
        None => String::new(),
    };
    for c in clips {
        while !c.url.starts_with(&base) {
            base.pop();
            match base.rfind('/') {
                Some(i) => base.truncate(i + 1),
                None => base.clear(),
            }
        }
    }
    // Never below the scheme's `//`: a recipe names one origin.
    if base.matches('/').count() < 3 {
        return Err(CodecError::Invalid {
            field: "recipe base URL",
            reason: "the clips do not come from one site".into(),
        });
    }
    let roles: Vec<Role> = clips
        .iter()
        .map(|c| match c.role {
            RecipeRole::Neutral => Role::Neutral,
            RecipeRole::Styled => Role::Styled {
                attribute: attribute.to_string(),
            },
        })
        .collect();
    let keys: Vec<(&str, &Role, Option<&str>)> = clips
        .iter()
        .zip(&roles)
        .map(|(c, role)| (&c.url[base.len()..], role, c.content.as_deref()))
        .collect();
    let contents = training_contents(&keys);
    let clips = clips
        .iter()
        .zip(contents)
        .map(|(c, content)| RecipeClip {
            content,
            path: c.url[base.len()..].to_string(),
            role: c.role,
        })
        .collect();
    Ok(Recipe {
        attribute: attribute.to_string(),
        preset,
        gp_cycles,
        base_url: base,
        clips,
    })
}

/// The `#r=` link of a training job, with its QR code.
pub fn job_recipe_share(recipe: &Recipe, page_url: &str) -> Result<LinkShare, CodecError> {
    let payload = recipe::encode(recipe)?;
    LinkShare::new(ShareLink::new(app_origin(page_url), Kind::Recipe, &payload))
}

/// A shared filter as the page lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenedFilter {
    pub attribute: String,
    pub preset: String,
    /// Training clip names with their roles (`neutral`, `styled:elderish`).
    pub clips: Vec<(String, String)>,
    /// The joints a clip needs: the motion root, then the layout.
    pub expected_joints: Vec<String>,
    /// The filter as a filter file, for the Workers (`loadFilter`).
    pub file_bytes: Vec<u8>,
}

/// What an opened link holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Opened {
    Filter(OpenedFilter),
    /// The clips' full URLs come from [`Recipe::url`].
    Recipe(Recipe),
}

/// The joints a clip needs for `filter`: its motion root, then its layout.
pub fn expected_joints(filter: &StyleFilter) -> Vec<String> {
    let mut names = vec![filter.motion_root.clone()];
    names.extend(
        filter
            .joints
            .iter()
            .filter(|j| **j != filter.motion_root)
            .cloned(),
    );
    names
}

/// [`expected_joints`] of a filter file (the page's own filters: a clip
/// with another skeleton is mapped onto them as onto a shared one).
pub fn filter_file_expected_joints(file_name: &str, bytes: &[u8]) -> Result<Vec<String>, Error> {
    Ok(expected_joints(&read_filter_file(file_name, bytes)?))
}

/// Decodes a link (the whole URL, its fragment or a bare `f=`/`r=` value).
pub fn open_link(link: &str) -> Result<Opened, Error> {
    Ok(match decode_link(link)? {
        Shared::Filter(filter) => Opened::Filter(OpenedFilter {
            attribute: filter.attribute.clone(),
            preset: filter.provenance.preset.clone(),
            clips: filter.provenance.clips.clone(),
            expected_joints: expected_joints(&filter),
            file_bytes: filter_file_bytes(&filter)?,
        }),
        Shared::Recipe(recipe) => Opened::Recipe(recipe),
    })
}

/// A clip fitted to a filter's joints: mapped joints renamed to the
/// filter's names, and every unmapped filter joint added as a still leaf
/// under the clip's first root (zero offset, zero rotation), so the filter
/// reads the rest pose there and its output for it moves nothing visible.
/// The user chooses this ("Go on") after seeing the unmapped list.
pub fn fit_clip(clip: &Clip, mapping: &JointMapping) -> Clip {
    let mut out = rename_for_filter(clip, mapping);
    let Some(root) = out.skeleton.roots().next() else {
        return out;
    };
    let old_channels = out.channel_count();
    let frames = out.frame_count();
    let order = [Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];
    let mut first_channel = old_channels;
    for name in &mapping.unmapped {
        out.skeleton.joints.push(Joint {
            name: name.clone(),
            parent: Some(root),
            offset: [0.0; 3],
            channels: order.to_vec(),
            first_channel,
            end_site: Some([0.0; 3]),
        });
        first_channel += order.len();
    }
    let added = first_channel - old_channels;
    if added > 0 {
        let mut values = Vec::with_capacity(frames * first_channel);
        for f in 0..frames {
            values.extend_from_slice(&clip.values[f * old_channels..(f + 1) * old_channels]);
            values.extend(std::iter::repeat_n(0.0, added));
        }
        out.values = values;
    }
    out.name = fitted_name(&clip.name);
    out
}

/// `walk.bvh` fitted to a filter is listed as `walk.mapped.bvh`.
pub fn fitted_name(clip_name: &str) -> String {
    let stem = clip_name
        .strip_suffix(".bvh")
        .or_else(|| clip_name.strip_suffix(".BVH"))
        .unwrap_or(clip_name);
    format!("{stem}.mapped.bvh")
}

#[cfg(test)]
#[path = "page_tests.rs"]
mod tests;
