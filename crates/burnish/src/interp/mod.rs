//! Joint interpolation through nodes (the paper's Section 2.2-2.3): linear, LSPB, piecewise quintic,
//! quintic B-spline.
