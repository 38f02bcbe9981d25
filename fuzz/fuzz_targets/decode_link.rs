//! Any input to the share-link decoder returns a value (never panics,
//! never allocates past the codec's ceilings: libFuzzer's RSS limit
//! catches that). Half the inputs are link text; the other half are sealed
//! into a valid envelope first, so the fuzzer reaches the body decoders of
//! both link kinds behind base64 and deflate. A filter that decodes must
//! re-encode, and decoding that returns a value too.
#![no_main]

use libfuzzer_sys::fuzz_target;
use stylefilter::codec::envelope::{seal, Kind};
use stylefilter::codec::{decode_link, encode_filter, CompactOptions, Shared};

fuzz_target!(|data: &[u8]| {
    let Some((&selector, rest)) = data.split_first() else {
        return;
    };
    let link = match selector % 4 {
        0 => format!("#f={}", String::from_utf8_lossy(rest)),
        1 => format!("#f={}", seal(Kind::Filter, 1, rest)),
        2 => format!("#r={}", seal(Kind::Recipe, 1, rest)),
        // Format 2: the stepped training table and hyperparameters by kind.
        _ => format!("#f={}", seal(Kind::Filter, 2, rest)),
    };
    match decode_link(&link) {
        Ok(Shared::Filter(filter)) => {
            for options in [CompactOptions::fine(), CompactOptions::qr()] {
                let again = encode_filter(&filter, &options).expect("re-encode");
                let _ = decode_link(&format!("#f={again}"));
            }
        }
        Ok(Shared::Recipe(_)) => {}
        Err(e) => {
            assert!(e.code().starts_with("codec."));
            let _ = e.to_string();
        }
    }
});
