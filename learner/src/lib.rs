//! Placeholder: the learner library.
