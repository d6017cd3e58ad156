//! The names of the time integrators a run can use, shared by the experiment files and the
//! simulation (`validate::simulate`, which implements them and documents their methods).

use std::fmt;

use serde::Serialize;

/// The time integrator of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta at the fixed step of the record.
    #[default]
    Rk4,
    /// Dormand–Prince 5(4) with its fourth-order dense output (MATLAB's `ode45`, SciPy's
    /// `RK45`).
    Dopri5,
    /// Dormand–Prince 8(5,3) with its seventh-order dense output (Hairer's DOP853, SciPy's
    /// `DOP853`).
    Dop853,
    /// The L-stable SDIRK of order 4 (5 stages, `γ = 1/4`, stiffly accurate) with an
    /// embedded order 3, simplified Newton on the arm's Jacobian, and a quintic Hermite
    /// dense output in `Q` (its derivative in `Q̇`).
    Sdirk4,
    /// Hairer's RODAS4: the L-stable, stiffly accurate Rosenbrock method of order 4 (6 stages,
    /// `γ = 1/4`) with an embedded order 3, linearly implicit in the arm's Jacobian (no
    /// Newton iteration), and a quintic Hermite dense output.
    Rodas4,
    /// Steinebach's Rodas5P: the L-stable, stiffly accurate Rosenbrock method of order 5
    /// (8 stages) with an embedded order 4, linearly implicit in the arm's Jacobian, and a
    /// quintic Hermite dense output.
    Rodas5p,
}

impl Integrator {
    /// Every integrator, in the order the command lists them.
    pub const ALL: [Integrator; 6] = [
        Integrator::Rk4,
        Integrator::Dopri5,
        Integrator::Dop853,
        Integrator::Sdirk4,
        Integrator::Rodas4,
        Integrator::Rodas5p,
    ];

    /// The name the command, the experiment file and Python use.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Rk4 => "rk4",
            Integrator::Dopri5 => "dopri5",
            Integrator::Dop853 => "dop853",
            Integrator::Sdirk4 => "sdirk4",
            Integrator::Rodas4 => "rodas4",
            Integrator::Rodas5p => "rodas5p",
        }
    }

    /// The integrator named `name` (see [`Integrator::name`]).
    pub fn parse(name: &str) -> Option<Integrator> {
        Integrator::ALL.into_iter().find(|i| i.name() == name)
    }

    /// Whether the method chooses its steps by a tolerance (every one but RK4).
    pub fn is_adaptive(self) -> bool {
        self != Integrator::Rk4
    }
}

impl fmt::Display for Integrator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
