//! The AVX2 copy of the residual's loops (`sphmls::simd`) gives the baseline's
//! results bit for bit, in 2D and 3D, Euler and Navier-Stokes, fixed and
//! moving particles, both area forms and both reconstructions, with the
//! quadratic basis and the cubic one (10 terms in 2D, the 20 of
//! `mls::MAX_TERMS` in 3D).

use sphmls::physics::Viscosity;
use sphmls::scheme::{residual, Rates};
use sphmls::{
    simd, AreaForm, Cloud, Domain, FaceGradient, Geometry, IdealGas, Point, Primitive,
    Reconstruction, RiemannSolver, SchemeOptions, State,
};
use std::sync::Mutex;

/// A smooth, non-trivial state: every component varies along every axis.
fn wavy_state<const D: usize>(cloud: &Cloud<D>, gas: &IdealGas) -> Vec<State<D>> {
    cloud
        .x
        .iter()
        .map(|x| {
            let phase: f64 = x
                .iter()
                .enumerate()
                .map(|(d, v)| (d as f64 + 1.0) * v)
                .sum();
            gas.conservative(&Primitive {
                rho: 1.0 + 0.1 * phase.sin(),
                u: std::array::from_fn(|d| 0.3 * (phase + d as f64).cos()),
                p: 1.0 + 0.05 * (2.0 * phase).cos(),
            })
        })
        .collect()
}

/// `simd::set_enabled` is process-wide: the tests of this file take turns.
static SWITCH: Mutex<()> = Mutex::new(());

/// The rates with the vector path on and off, compared bit for bit.
fn assert_paths_agree<const D: usize>(cloud: &Cloud<D>, options: &SchemeOptions, moving: bool) {
    let _turn = SWITCH.lock().unwrap();
    let states = wavy_state(cloud, &options.gas);
    let transport: Vec<Point<D>> = if moving {
        states.iter().map(|u| u.mom.map(|m| m / u.rho)).collect()
    } else {
        vec![[0.0; D]; cloud.len()]
    };
    let geometry = Geometry::build(cloud, options).unwrap();
    let evaluate = |vector: bool| {
        simd::set_enabled(vector);
        let mut rates = Rates::zeros(cloud.len());
        residual(options, &geometry, cloud, &states, &transport, &mut rates);
        simd::set_enabled(true);
        rates
    };
    let (vector, baseline) = (evaluate(true), evaluate(false));
    let bits = |r: &Rates<D>| -> Vec<u64> {
        r.conserved
            .iter()
            .flat_map(|u| u.to_vec())
            .chain(r.volume.iter().copied())
            .map(f64::to_bits)
            .collect()
    };
    assert!(
        bits(&vector) == bits(&baseline),
        "vector and baseline residuals differ (D = {D}, {options:?}, moving {moving})"
    );
}

/// [`variants`] with the cubic basis.
fn cubic_variants() -> Vec<SchemeOptions> {
    variants()
        .into_iter()
        .map(|options| SchemeOptions {
            degree: 3,
            ..options
        })
        .collect()
}

fn variants() -> Vec<SchemeOptions> {
    let viscous = Viscosity::constant(0.01, 0.71).unwrap();
    let mut all = Vec::new();
    for area in [AreaForm::Symmetric, AreaForm::Strong] {
        for reconstruction in [Reconstruction::Conservative, Reconstruction::Primitive] {
            for viscosity in [None, Some(viscous)] {
                all.push(SchemeOptions {
                    area,
                    reconstruction,
                    viscosity,
                    riemann: RiemannSolver::RusanovLowMach,
                    ..SchemeOptions::default()
                });
            }
        }
    }
    // The odd-even fixes, after the others so that the 3D
    // test's step_by(3) keeps picking the same variants.
    all.push(SchemeOptions {
        area: AreaForm::Strong,
        viscosity: Some(viscous),
        face_gradient: FaceGradient::Corrected,
        jump_damping: 0.5,
        ..SchemeOptions::default()
    });
    all.push(SchemeOptions {
        reconstruction: Reconstruction::Primitive,
        jump_damping: 0.5,
        ..SchemeOptions::default()
    });
    all
}

#[test]
fn vector_path_matches_the_baseline_in_2d() {
    let domain = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
    let cloud = Cloud::jittered(domain, [16, 16], 1.5, 0.25, 7).unwrap();
    for options in variants() {
        for moving in [false, true] {
            assert_paths_agree(&cloud, &options, moving);
        }
    }
}

#[test]
fn vector_path_matches_the_baseline_in_3d() {
    let domain = Domain::periodic([0.0; 3], [1.0; 3]).unwrap();
    let cloud = Cloud::jittered(domain, [7, 7, 7], 1.5, 0.2, 3).unwrap();
    for options in variants().into_iter().step_by(3) {
        assert_paths_agree(&cloud, &options, false);
    }
    assert_paths_agree(&cloud, &variants()[1], true);
}

#[test]
fn vector_path_matches_the_baseline_with_a_cubic_basis_in_2d() {
    let domain = Domain::periodic([0.0; 2], [1.0; 2]).unwrap();
    let cloud = Cloud::jittered(domain, [16, 16], 1.5, 0.25, 7).unwrap();
    for options in cubic_variants() {
        for moving in [false, true] {
            assert_paths_agree(&cloud, &options, moving);
        }
    }
}

#[test]
fn vector_path_matches_the_baseline_with_a_cubic_basis_in_3d() {
    let domain = Domain::periodic([0.0; 3], [1.0; 3]).unwrap();
    let cloud = Cloud::jittered(domain, [7, 7, 7], 1.5, 0.2, 3).unwrap();
    for options in cubic_variants().into_iter().step_by(3) {
        assert_paths_agree(&cloud, &options, false);
    }
    assert_paths_agree(&cloud, &cubic_variants()[1], true);
}
