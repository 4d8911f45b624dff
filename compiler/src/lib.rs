//! # sortie-compiler
