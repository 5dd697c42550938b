//! SSDO-C on the GPU: the pass an engine embeds.
