//! Modal parameters by peak picking: natural frequencies, damping, mode shapes and MAC.
