//! Studies that combine the layers of the crate: the mode-count convergence of the
//! assumed-modes frequencies against the exact continuous arm, with the largest stable RK4
//! step of each model ([`convergence`], docs/ACCURACY.md), and which model variant the paper
//! simulated ([`variants`], REPRODUCTION.md).

pub mod accuracy_figures;
pub mod convergence;
pub mod docs_figures;
pub mod reference;
pub mod time_convergence;
pub mod time_domain_figure;
pub mod variants;
