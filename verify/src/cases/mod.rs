//! The registry of verification cases, one module per paper case.

use crate::harness::Case;

mod clouds;
mod common;
mod cylinder;
mod history;
mod hit;
mod mls_1d;
mod mls_2d;
mod mls_accuracy;
mod params;
mod readings;
mod tgv_2d;
mod tgv_3d;
mod vortex;
mod walls;

/// Every registered case, in the order `verify all` runs and `verify list` shows them.
pub fn all() -> Vec<Box<dyn Case>> {
    let [c40, c100, c185] = cylinder::cases();
    vec![
        Box::new(mls_1d::Mls1d),
        Box::new(mls_2d::Mls2d),
        Box::new(vortex::Vortex),
        Box::new(tgv_2d::TaylorGreen2d),
        Box::new(walls::Walls),
        Box::new(c40),
        Box::new(c100),
        Box::new(c185),
        Box::new(tgv_3d::TaylorGreen3d),
        Box::new(hit::Hit),
        Box::new(clouds::Clouds),
    ]
}

/// The case called `name`, if one is registered.
pub fn find(name: &str) -> Option<Box<dyn Case>> {
    all().into_iter().find(|case| case.name() == name)
}

/// Names of all registered cases, for error messages and listings.
pub fn names() -> Vec<&'static str> {
    all().iter().map(|case| case.name()).collect()
}
