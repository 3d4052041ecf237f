//! The name of a reading of the paper's scheme: **paper** is the scheme as
//! the paper states it, eq. (10) with the symmetric area of eq. (7),
//! conservative variables reconstructed at the midpoints (eq. 16), the
//! Rusanov flux (eqs. 14-15), the fits' face gradients in the viscous flux
//! (eq. 17), no jump damping and no low-Mach correction, with the basis
//! degree k as its parameter (the paper names none; DESIGN.md 2.1). Every fix
//! the project adds is a named switch on top of it, so a report names the
//! configuration of each run in one line: `paper (k = 2)`, or
//! `paper (k = 3) + strong area + jump damping 0.5 + low-Mach Rusanov`.

use std::fmt;

use crate::boundary::NoSlipGhosts;
use crate::scheme::{JumpResidual, SchemeOptions};

/// A reading: the basis degree and the switches on, in a fixed order.
#[derive(Clone, Debug, PartialEq)]
pub struct Reading {
    pub degree: usize,
    /// Each switch's label, in the order of [`Reading::of`].
    pub switches: Vec<String>,
}

impl Reading {
    /// The reading of `options`. Its switches, each the option's own label,
    /// come in this order: the area form (eq. 7), the reconstructed variables
    /// (eq. 16), the jump damping alpha, the Riemann solver (eqs. 14-15), the
    /// face gradient (eq. 17; named only with viscosity, since without it the
    /// viscous flux is not formed), the weight. The gas and the viscosity are
    /// the physics of a case, not a reading.
    pub fn of(options: &SchemeOptions) -> Self {
        let paper = SchemeOptions::default();
        let mut switches = Vec::new();
        let mut switch = |on: bool, label: &str| {
            if on {
                switches.push(label.to_string());
            }
        };
        switch(options.area != paper.area, options.area.label());
        switch(
            options.reconstruction != paper.reconstruction,
            options.reconstruction.label(),
        );
        let residual = match options.jump_residual {
            JumpResidual::Midpoint => String::new(),
            other => format!(" ({} residual)", other.name()),
        };
        switch(
            options.jump_damping != paper.jump_damping,
            &format!("jump damping {}{residual}", options.jump_damping),
        );
        switch(options.riemann != paper.riemann, options.riemann.label());
        switch(
            options.viscosity.is_some() && options.face_gradient != paper.face_gradient,
            options.face_gradient.label(),
        );
        switch(options.weight != paper.weight, options.weight.label());
        Self {
            degree: options.degree,
            switches,
        }
    }

    /// This reading on walls with `ghosts` no-slip ghosts: the odd mirror
    /// ghosts of DESIGN.md 3 are the reading's (the paper gives no wall
    /// formula), the Taylor term is a switch, named last.
    pub fn with_walls(mut self, ghosts: NoSlipGhosts) -> Self {
        if ghosts != NoSlipGhosts::Odd {
            self.switches.push(ghosts.label().to_string());
        }
        self
    }

    /// Whether no switch is on: the scheme exactly as the paper states it.
    pub fn is_paper(&self) -> bool {
        self.switches.is_empty()
    }
}

impl fmt::Display for Reading {
    /// `paper (k = K)`, then ` + switch` for each switch on.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "paper (k = {})", self.degree)?;
        for switch in &self.switches {
            write!(f, " + {switch}")?;
        }
        Ok(())
    }
}

impl SchemeOptions {
    /// The [`Reading`] these options run.
    pub fn reading(&self) -> Reading {
        Reading::of(self)
    }

    /// Whether these options are the paper's scheme, at any degree.
    pub fn is_paper(&self) -> bool {
        self.reading().is_paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mls::Weight;
    use crate::physics::{RiemannSolver, Viscosity};
    use crate::scheme::{AreaForm, FaceGradient, Reconstruction};

    fn viscous() -> SchemeOptions {
        SchemeOptions {
            viscosity: Some(Viscosity::constant(0.01, 0.72).unwrap()),
            ..SchemeOptions::default()
        }
    }

    #[test]
    fn the_default_is_the_paper() {
        let options = SchemeOptions::default();
        assert!(options.is_paper());
        assert_eq!(options.reading().to_string(), "paper (k = 2)");
        let cubic = SchemeOptions {
            degree: 3,
            ..viscous()
        };
        assert!(cubic.is_paper());
        assert_eq!(cubic.reading().to_string(), "paper (k = 3)");
    }

    #[test]
    fn each_single_switch_is_named() {
        let cases = [
            (
                SchemeOptions {
                    area: AreaForm::Strong,
                    ..viscous()
                },
                "strong area",
            ),
            (
                SchemeOptions {
                    area: AreaForm::Conservative,
                    ..viscous()
                },
                "conservative area",
            ),
            (
                SchemeOptions {
                    reconstruction: Reconstruction::Primitive,
                    ..viscous()
                },
                "primitive reconstruction",
            ),
            (
                SchemeOptions {
                    jump_damping: 0.5,
                    ..viscous()
                },
                "jump damping 0.5",
            ),
            (
                SchemeOptions {
                    jump_damping: 0.1,
                    jump_residual: JumpResidual::Hermite,
                    ..viscous()
                },
                "jump damping 0.1 (hermite residual)",
            ),
            (
                SchemeOptions {
                    riemann: RiemannSolver::RusanovLowMach,
                    ..viscous()
                },
                "low-Mach Rusanov",
            ),
            (
                SchemeOptions {
                    face_gradient: FaceGradient::Corrected,
                    ..viscous()
                },
                "corrected face gradient",
            ),
            (
                SchemeOptions {
                    weight: Weight::Exponential,
                    ..viscous()
                },
                "exponential weight",
            ),
        ];
        for (options, switch) in cases {
            assert!(!options.is_paper(), "{switch}");
            assert_eq!(
                options.reading().to_string(),
                format!("paper (k = 2) + {switch}")
            );
        }
    }

    #[test]
    fn switches_come_in_a_fixed_order() {
        let options = SchemeOptions {
            degree: 3,
            face_gradient: FaceGradient::Corrected,
            riemann: RiemannSolver::RusanovLowMach,
            jump_damping: 0.5,
            area: AreaForm::Strong,
            ..viscous()
        };
        assert_eq!(
            options
                .reading()
                .with_walls(NoSlipGhosts::Taylor)
                .to_string(),
            "paper (k = 3) + strong area + jump damping 0.5 + low-Mach Rusanov \
             + corrected face gradient + Taylor wall ghosts"
        );
    }

    #[test]
    fn an_unused_face_gradient_and_odd_ghosts_are_no_switch() {
        let inviscid = SchemeOptions {
            face_gradient: FaceGradient::Corrected,
            ..SchemeOptions::default()
        };
        assert!(inviscid.is_paper());
        let walls = viscous().reading().with_walls(NoSlipGhosts::Odd);
        assert!(walls.is_paper());
        assert!(!viscous()
            .reading()
            .with_walls(NoSlipGhosts::Taylor)
            .is_paper());
    }
}
