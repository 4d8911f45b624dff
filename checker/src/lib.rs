//! # sortie-checker
