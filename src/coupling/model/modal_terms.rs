//! What acts on the modal coordinates at one flight condition besides the SE/LPT strip
//! loads and the structure: the lifting-surface correction's operators and the spindle's
//! actuator command (and, for the describing function, a linear actuator spring).

use crate::coupling::loads::correction::CorrectionOperators;

/// What acts on the modal coordinates at one flight condition besides the SE/LPT loads and
/// the structure: the lifting-surface correction and the spindle's actuator.
#[derive(Clone, Copy, Debug, Default)]
pub struct ModalTerms<'a> {
    /// The correction's operators at the flight condition (None: strip theory).
    pub correction: Option<&'a CorrectionOperators>,
    /// The actuator command δ \[rad\] (spindle mount; ignored when clamped).
    pub delta: f64,
    /// A linear actuator spring k_e [N·m/rad] in place of the dead zone (the describing
    /// function of the free-play analysis); None: the dead zone.
    pub actuator_stiffness: Option<f64>,
}

impl<'a> ModalTerms<'a> {
    /// The terms with the correction alone.
    pub fn corrected(correction: Option<&'a CorrectionOperators>) -> Self {
        Self {
            correction,
            ..Self::default()
        }
    }
}
