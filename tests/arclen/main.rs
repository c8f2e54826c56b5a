//! Arc length and its inverse: accuracy against closed forms and an independent reference, the inverse, and properties.

mod accuracy;
mod inverse;
mod props;
#[allow(dead_code)]
mod reference;
