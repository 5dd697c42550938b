//! SSDO-B on the GPU: the pass an engine embeds.
