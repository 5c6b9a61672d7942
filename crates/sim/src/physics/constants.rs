//! Physical constants (CODATA exact values), in their own module so the model's equations and
//! the parameter layer both depend on them without depending on each other.

/// Speed of light in vacuum, m/s.
pub const SPEED_OF_LIGHT_MPS: f64 = 299_792_458.0;
/// Boltzmann's constant, J/K.
pub const BOLTZMANN_J_PER_K: f64 = 1.380_649e-23;
