//! SVG plots for reports and the design tool (being written).
