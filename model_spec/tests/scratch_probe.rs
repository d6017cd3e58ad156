mod common;
use model_spec::*;
#[test]
fn probe() {
    let link = LinkSpec { rho: 0.2, ei: 1.0, length: 0.5 };
    let m = link.mass();
    for mu in [0.0, 1.0, 1e2, 1e4] {
        for iota in [0.0, 1.0, 1e2, 1e3, 1e4, 1e5] {
            let tip = TipLoad { mass: mu * m, inertia: iota * m * 0.25 };
            let modes = clamped_mass_modes(&link, tip, 6).unwrap();
            let r = common::residuals(&modes, &GaussLegendre::modal());
            eprintln!("mu {mu:e} iota {iota:e}: moment {:.1e} shear {:.1e} orth {:.1e} stiff {:.1e}", r.moment, r.shear, r.orthonormality, r.stiffness);
        }
    }
}
