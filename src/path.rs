//! Evaluating and sampling a built path by arc length.
