//! SSDO-A in f64: the reference its GPU passes are tested against.
