//! The shipped modules compiled into the library (`shaders/*.wgsl`, embedded by `build.rs`):
//! what `render` hands out without the `generate` feature, so an engine that runs the curated
//! variants needs no template engine.

include!(concat!(env!("OUT_DIR"), "/prebuilt.rs"));

/// Whether this build renders templates at run time (the `generate` feature); without it only
/// the prebuilt modules exist.
pub const GENERATES: bool = cfg!(feature = "generate");

/// The prebuilt WGSL of a module by its stem (`{variant}.{pass}`, [`crate::Module::stem`]).
pub fn wgsl(stem: &str) -> Option<&'static str> {
    PREBUILT
        .binary_search_by(|(s, _)| (*s).cmp(stem))
        .ok()
        .map(|i| PREBUILT[i].1)
}

/// The stems of every prebuilt module, sorted.
pub fn stems() -> impl Iterator<Item = &'static str> {
    PREBUILT.iter().map(|(s, _)| *s)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_table_is_sorted_and_finds_what_it_holds() {
        assert!(super::PREBUILT.len() > 100, "shaders/ is embedded");
        assert!(super::PREBUILT.windows(2).all(|w| w[0].0 < w[1].0));
        for (stem, text) in super::PREBUILT {
            assert_eq!(super::wgsl(stem), Some(*text));
        }
        assert_eq!(super::wgsl("no-such-variant.rows"), None);
    }
}
