//! # sortie-dsl
