//! The `noisefield` command-line front end.
