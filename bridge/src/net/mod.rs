//! Network packet layouts the bridge speaks to other simulators: pure
//! encoders and decoders, no sockets (docs/design.md §12).

pub mod fgfs_native;
