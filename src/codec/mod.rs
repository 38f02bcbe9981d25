//! Filters shared as links: `https://<app>/#f=<payload>` (issue 6).
//!
//! The payload is base64url (no padding) of `"SFf"`, a format version byte
//! and a raw-deflate body ([`envelope`]). The body is the filter in a
//! compact quantised form ([`v1`]): the joint layout it expects, the model
//! as truncated DCT series of its training table plus hyperparameters
//! (the GP weights are re-solved on decode), the step-size ratio, default
//! α, label and provenance. It rides in the fragment, so no server sees it.
//!
//! Every link is hostile input: decoding checks each layer's size before
//! the next allocates, every count against a ceiling ([`limits`]), every
//! number for finiteness and range, every name for markup, and ends by
//! factoring the rebuilt GPs, so a link that decodes is a filter that
//! applies. Errors are [`CodecError`] values with stable `codec.*` codes.
//!
//! - [`recipe`]: `#r=` links that say how to retrain instead.
//! - [`qr`]: the link as a QR code, drawn as SVG.
//! - [`joint_map`]: mapping another skeleton's joint names onto the
//!   filter's layout.
//! - [`fidelity`]: how far the decoded filter's output is from the
//!   original's (the size/fidelity table).

mod compact;
pub mod envelope;
pub mod error;
pub mod fidelity;
pub mod joint_map;
pub mod page;
pub mod qr;
pub mod recipe;
mod stepped;
mod v1;
mod wire;

pub use envelope::Kind;
pub use error::CodecError;

use crate::filter::StyleFilter;

/// The largest QR code (version 40, low error correction) holds this many
/// bytes: a link up to it can be printed.
pub const QR_MAX_BYTES: usize = 2953;

/// The newest format [`encode_filter`] writes (2: the stepped table of
/// [`stepped`], for [`CompactOptions::steps`]; the exact and the older
/// truncated forms stay version 1). Readers keep every older version.
pub const FORMAT_VERSION: u8 = 2;

/// Ceilings on what a link may ask the decoder to allocate or compute.
pub mod limits {
    /// Inflated filter body.
    pub const MAX_FILTER_BODY: usize = 1024 * 1024;
    pub const MAX_JOINTS: usize = 256;
    pub const MAX_DIM: usize = 3 * (MAX_JOINTS + 1);
    pub const MAX_NAME_BYTES: usize = 64;
    pub const MAX_LABEL_BYTES: usize = 64;
    pub const MAX_CLIPS: usize = 64;
    pub const MAX_PARTS: usize = 64;
    /// The learner's own ceiling on GP rows (`LearnParams::max_gp_rows`).
    pub const MAX_ROWS: usize = 400;
    /// Pairwise squared differences the GP precomputes: rows²/2 × inputs.
    pub const MAX_PAIR_WORK: usize = 8_000_000;
    /// |log hyperparameter|: beyond it `exp` is absurd for a pose GP.
    pub const MAX_LOG_PARAM: f64 = 100.0;
    pub const MIN_STEP_RATIO: f64 = 0.05;
    pub const MAX_STEP_RATIO: f64 = 20.0;
}

/// How coarsely the model is kept (`share table`, `tests/codec_fidelity.rs`
/// measure each choice).
///
/// Measured on the dataset walks (six attributes, `share table`): the
/// trained GPs are near-interpolants (log noise −11 to −64), so their
/// predictions on other contents hang on the training table's low-order
/// digits ([`fidelity::conditioning`]: moving the training poses by
/// ±1e-4 rad moves the unified filters' own output by 0.7-1.1° worst RMS,
/// the paper's by ~30°). The QR-sized forms (dct6 6b, links of 2,954-2,979
/// bytes from a 40-byte origin) are 6-13° RMS off (unified) and 38-80°
/// (paper); 16-bit coefficients stay within 0.07° for the unified preset
/// (11.6 KB links) but not the paper's (2-18°); the paper preset needs
/// the exact table. The unified preset now trains under a noise floor
/// (`filter::NoiseFloor::UNIFIED`, 0.1 rad), and its walk filters have a
/// QR form ([`CompactOptions::qr`], format 2) within 0.5° (0.12-0.37°
/// worst RMS, 2,829-2,939-byte links). Links carry the exact form
/// ([`CompactOptions::exact`]) by default; [`filter_qr_link`] gives the
/// QR form of a floored filter when it fits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompactOptions {
    /// DCT coefficients kept per training-pose column.
    pub pose_coefficients: usize,
    pub pose_bits: u8,
    /// DCT coefficients kept per delta column.
    pub delta_coefficients: usize,
    pub delta_bits: u8,
    /// Bits per log-hyperparameter.
    pub param_bits: u8,
    pub offset_bits: u8,
    pub rotation_bits: u8,
    /// Format 2: every DCT coefficient of the training table on an
    /// absolute grid (the `*_coefficients` and table `*_bits` then unused).
    pub steps: Option<TableSteps>,
}

/// Format 2's training-table grids ([`stepped`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableSteps {
    /// Grid of the training poses' DCT coefficients, radians.
    pub pose_step_rad: f64,
    /// Grid of the training deltas' DCT coefficients, radians.
    pub delta_step_rad: f64,
    /// Send `t + f(x̃) − f(x)` instead of the targets `t` (see `v1`).
    pub correct_targets: bool,
}

impl Default for CompactOptions {
    fn default() -> Self {
        CompactOptions {
            pose_coefficients: 12,
            pose_bits: 8,
            delta_coefficients: 12,
            delta_bits: 8,
            param_bits: 8,
            offset_bits: 12,
            rotation_bits: 16,
            steps: None,
        }
    }
}

impl CompactOptions {
    /// Every coefficient, 16 bits: the long link's near-exact form.
    pub fn fine() -> CompactOptions {
        CompactOptions {
            pose_coefficients: usize::MAX,
            pose_bits: 16,
            delta_coefficients: usize::MAX,
            delta_bits: 16,
            param_bits: 16,
            offset_bits: 16,
            rotation_bits: 16,
            steps: None,
        }
    }

    /// The QR-sized form (format 2): the training table's DCT coefficients
    /// on a 0.01 rad (poses) and 0.03 rad (deltas) grid, hyperparameters at
    /// 8 bits per kind. Measured on the six dataset walk filters of the
    /// unified preset with its noise floor (`share table`): links of
    /// 2,829-2,939 bytes from a 40-byte origin, 0.12-0.37° worst RMS on
    /// the test contents. Without a noise floor no such form exists (6-13°
    /// at QR size, see above).
    pub fn qr() -> CompactOptions {
        CompactOptions {
            param_bits: 8,
            steps: Some(TableSteps {
                pose_step_rad: 0.01,
                delta_step_rad: 0.03,
                correct_targets: false,
            }),
            ..CompactOptions::default()
        }
    }

    /// Raw f64 everywhere: the decoded filter is the original bit for bit.
    pub fn exact() -> CompactOptions {
        let e = compact::EXACT;
        CompactOptions {
            pose_coefficients: usize::MAX,
            pose_bits: e,
            delta_coefficients: usize::MAX,
            delta_bits: e,
            param_bits: e,
            offset_bits: e,
            rotation_bits: e,
            steps: None,
        }
    }
}

/// The `f=` payload of `filter` (base64url text).
pub fn encode_filter(filter: &StyleFilter, options: &CompactOptions) -> Result<String, CodecError> {
    let (version, body) = v1::encode(filter, options)?;
    Ok(envelope::seal(Kind::Filter, version, &body))
}

/// A link to the app with a filter in its fragment.
#[derive(Clone, Debug, PartialEq)]
pub struct ShareLink {
    pub link: String,
    /// Length of `link` in bytes.
    pub bytes: usize,
    /// Whether it fits a QR code ([`QR_MAX_BYTES`]).
    pub fits_qr: bool,
}

impl ShareLink {
    /// `origin` (any fragment of it dropped) + `#<key>=` + `payload`.
    pub fn new(origin: &str, kind: Kind, payload: &str) -> ShareLink {
        let base = origin.split('#').next().unwrap_or("");
        let link = format!("{base}#{}={payload}", kind.key());
        ShareLink {
            bytes: link.len(),
            fits_qr: link.len() <= QR_MAX_BYTES,
            link,
        }
    }
}

/// The share link of `filter` at `origin`: the exact form, which gives
/// the sender's filter back bit for bit.
pub fn filter_link(origin: &str, filter: &StyleFilter) -> Result<ShareLink, CodecError> {
    filter_link_with(origin, filter, &CompactOptions::exact())
}

/// What the QR form promises the receiver: its output stays within this
/// RMS joint rotation of the exact filter's. Measured on the dataset walks
/// (six unified attributes, every test content, `tests/codec_fidelity.rs`):
/// 0.12-0.37° worst RMS; the page labels the compact link with this bound.
pub const QR_FORM_MAX_RMS_DEG: f64 = 0.5;

/// The QR form ([`CompactOptions::qr`]) of a filter trained with a noise
/// floor, when its link fits a QR code; `None` otherwise (a filter without
/// a floor has no faithful QR form: see [`CompactOptions`]).
pub fn filter_qr_link(origin: &str, filter: &StyleFilter) -> Result<Option<ShareLink>, CodecError> {
    let floored = !filter.model.parts.is_empty()
        && filter
            .model
            .parts
            .iter()
            .all(|p| *p.gp.prior() != crate::gp::Prior::None);
    if !floored {
        return Ok(None);
    }
    let link = filter_link_with(origin, filter, &CompactOptions::qr())?;
    Ok(link.fits_qr.then_some(link))
}

pub fn filter_link_with(
    origin: &str,
    filter: &StyleFilter,
    options: &CompactOptions,
) -> Result<ShareLink, CodecError> {
    let payload = encode_filter(filter, options)?;
    Ok(ShareLink::new(origin, Kind::Filter, &payload))
}

/// Decodes an `f=` payload, dispatching on its format version, and checks
/// that the rebuilt model factors.
pub fn decode_filter(payload: &str) -> Result<StyleFilter, CodecError> {
    let (version, body) = envelope::open(Kind::Filter, payload, limits::MAX_FILTER_BODY)?;
    let filter = match version {
        1 | 2 => v1::decode(version, &body)?,
        found => {
            return Err(CodecError::Version {
                found,
                supported: FORMAT_VERSION,
            })
        }
    };
    filter.model.predictor().map_err(|e| CodecError::Model {
        reason: e.to_string(),
    })?;
    Ok(filter)
}

/// What a link carries, decoded.
#[derive(Clone, Debug)]
pub enum Shared {
    Filter(Box<StyleFilter>),
    Recipe(recipe::Recipe),
}

/// Decodes a whole link, a fragment or a bare `f=`/`r=` value.
pub fn decode_link(link: &str) -> Result<Shared, CodecError> {
    match envelope::split_fragment(link)? {
        (Kind::Filter, payload) => Ok(Shared::Filter(Box::new(decode_filter(payload)?))),
        (Kind::Recipe, payload) => Ok(Shared::Recipe(recipe::decode(payload)?)),
    }
}
