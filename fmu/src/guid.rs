//! The GUID of the model description, derived from its text so that it changes exactly
//! when the description changes. `build.rs` embeds it in the library and `cargo xtask fmu`
//! writes it into the packaged `modelDescription.xml`: both call this one function.

/// The text the source `modelDescription.xml` carries where the packaged file has the GUID.
pub const GUID_PLACEHOLDER: &str = "{@GUID@}";

const FNV_128_OFFSET_BASIS: u128 = 0x6c62272e07bb014262b821756295c58d;
const FNV_128_PRIME: u128 = 0x0000000001000000000000000000013b;

/// FNV-1a-128 of `source_xml` (the description with the placeholder), formatted like a
/// UUID: `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
pub fn guid_of(source_xml: &str) -> String {
    let hash = source_xml.bytes().fold(FNV_128_OFFSET_BASIS, |hash, byte| {
        (hash ^ u128::from(byte)).wrapping_mul(FNV_128_PRIME)
    });
    let hex = format!("{hash:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_text_hashes_to_the_offset_basis() {
        assert_eq!(guid_of(""), "{6c62272e-07bb-0142-62b8-21756295c58d}");
    }

    #[test]
    fn matches_the_published_fnv1a_128_vector_for_a() {
        assert_eq!(guid_of("a"), "{d228cb69-6f1a-8caf-7891-2b704e4a8964}");
    }

    #[test]
    fn one_changed_byte_changes_the_guid() {
        assert_ne!(guid_of("<a x=\"1\"/>"), guid_of("<a x=\"2\"/>"));
    }
}
