//! Placeholder: the plant models.
