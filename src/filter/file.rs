//! The filter file: what `stylefilter train` writes and every door reads
//! (the page's Worker, the CLI, share links decoded with `-o`).

use crate::filter::{FilterError, StyleFilter};

/// The filter file: compact JSON with exact float round trips (serde_json's
/// `float_roundtrip`), the bytes `stylefilter train` writes.
pub fn filter_file_bytes(filter: &StyleFilter) -> Result<Vec<u8>, FilterError> {
    serde_json::to_vec(filter).map_err(|e| FilterError::File {
        file: filter.attribute.clone(),
        reason: e.to_string(),
    })
}

/// Reads a filter file; `file_name` names it in the error.
pub fn read_filter_file(file_name: &str, bytes: &[u8]) -> Result<StyleFilter, FilterError> {
    // Through `from_str`, as every other JSON read here: `from_slice` would
    // monomorphise serde's visitors (Vec<f64>, strings, maps) a second time
    // for its byte reader, code the wasm carries twice.
    let text = std::str::from_utf8(bytes).map_err(|e| FilterError::File {
        file: file_name.to_string(),
        reason: format!("not a style filter file: not UTF-8 text ({e})"),
    })?;
    serde_json::from_str(text).map_err(|e| FilterError::File {
        file: file_name.to_string(),
        reason: format!("not a style filter file: {e}"),
    })
}
