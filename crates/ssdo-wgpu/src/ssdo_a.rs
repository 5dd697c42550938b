//! SSDO-A on the GPU: the pass an engine embeds.
