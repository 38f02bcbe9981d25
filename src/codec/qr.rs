//! A share link as a QR code, drawn as SVG here (the `qrcode` crate only
//! builds the module matrix: Reed-Solomon, placement, masking).
//!
//! Byte mode for the whole link (the link's mix of cases and symbols would
//! split into many segments otherwise, and byte mode reads back verbatim
//! in every reader), error correction level L (the lowest: a screen or a
//! poster is read close up, and L is what lets version 40 hold 2,953
//! bytes), the smallest version from 1 to 40 that holds the link.

use super::error::CodecError;
use super::QR_MAX_BYTES;
use qrcode::bits::Bits;
use qrcode::{Color, EcLevel, QrCode, Version};

/// Modules of light margin around the code (the standard's quiet zone).
const QUIET_MODULES: usize = 4;

/// The module matrix of `data`: `(width, dark modules row-major)`.
pub fn qr_matrix(data: &[u8]) -> Result<(usize, Vec<bool>), CodecError> {
    if data.len() > QR_MAX_BYTES {
        return Err(CodecError::TooLarge {
            field: "QR code data (bytes)",
            found: data.len() as u64,
            max: QR_MAX_BYTES as u64,
        });
    }
    for version in 1..=40 {
        let mut bits = Bits::new(Version::Normal(version));
        if bits.push_byte_data(data).is_err() || bits.push_terminator(EcLevel::L).is_err() {
            continue;
        }
        let code = QrCode::with_bits(bits, EcLevel::L).map_err(|e| CodecError::Invalid {
            field: "QR code",
            reason: e.to_string(),
        })?;
        let dark = code
            .to_colors()
            .into_iter()
            .map(|c| c == Color::Dark)
            .collect();
        return Ok((code.width(), dark));
    }
    Err(CodecError::TooLarge {
        field: "QR code data (bytes)",
        found: data.len() as u64,
        max: QR_MAX_BYTES as u64,
    })
}

/// The QR code of `link` as a standalone SVG document, `module_px` screen
/// pixels per module; dark modules are one path, on a white square.
pub fn qr_svg(link: &str, module_px: usize) -> Result<String, CodecError> {
    let (width, dark) = qr_matrix(link.as_bytes())?;
    let side = width + 2 * QUIET_MODULES;
    let px = side * module_px.clamp(1, 64);
    let mut path = String::with_capacity(dark.len() * 4);
    for y in 0..width {
        let mut x = 0;
        while x < width {
            if !dark[y * width + x] {
                x += 1;
                continue;
            }
            // One rectangle per horizontal run keeps the path short.
            let start = x;
            while x < width && dark[y * width + x] {
                x += 1;
            }
            path.push_str(&format!(
                "M{} {}h{}v1h-{}z",
                start + QUIET_MODULES,
                y + QUIET_MODULES,
                x - start,
                x - start
            ));
        }
    }
    Ok(format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{px}\" height=\"{px}\" \
         viewBox=\"0 0 {side} {side}\" shape-rendering=\"crispEdges\">\
         <rect width=\"{side}\" height=\"{side}\" fill=\"#fff\"/>\
         <path fill=\"#000\" d=\"{path}\"/></svg>"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smallest_version_at_level_l_is_chosen() {
        // Version 1-L holds 17 bytes in byte mode, version 40-L 2,953.
        assert_eq!(qr_matrix(&[b'a'; 17]).unwrap().0, 21);
        assert_eq!(qr_matrix(&[b'a'; 18]).unwrap().0, 25);
        assert_eq!(qr_matrix(&vec![b'a'; QR_MAX_BYTES]).unwrap().0, 177);
        let e = qr_matrix(&vec![b'a'; QR_MAX_BYTES + 1]).unwrap_err();
        assert_eq!(e.code(), "codec.too_large");
    }

    #[test]
    fn the_svg_draws_finder_patterns_inside_a_quiet_zone() {
        let svg = qr_svg("https://example.org/#f=abc", 4).unwrap();
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        // Version 2 (25 modules) + 2 × 4 quiet modules = 33; 4 px each.
        assert!(svg.contains("width=\"132\""), "{svg}");
        // The top-left finder's first row: 7 dark modules from (4, 4).
        assert!(svg.contains("M4 4h7v1h-7z"), "{svg}");
    }
}
