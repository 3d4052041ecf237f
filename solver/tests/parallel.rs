//! The distributed run ([`RankSimulation`]) against the single-process one,
//! without MPI: the ranks are threads of this process exchanging messages
//! over channels (`common::threads`), so the default build tests the
//! decomposition, the halo, the exchange plan and the reductions; `mpi.rs`
//! repeats it over MPI.

mod common;

use common::threads::{on_thread_ranks, ThreadRanks};
use common::{
    assert_real_halo, compare, lagrangian_vortex_2d, taylor_green_3d, vortex_2d, Case, TGV_N,
};
use sphmls::analysis::diagnostics::Totals;
use sphmls::checkpoint::Checkpoint;
use sphmls::parallel::{Alone, Halo, RankSimulation};
use sphmls::physics::RiemannSolver;
use sphmls::turbulence::{velocity_gradients, FlowStatistics};
use sphmls::{
    AreaForm, Cloud, Neighbours, Reconstruction, SchemeOptions, Simulation, State, Transport,
};
use std::ops::ControlFlow;

/// The single-process simulation of `case`, at its start.
fn one_process<const D: usize>(case: &Case<D>) -> Simulation<D> {
    moving_one_process(case, Transport::Eulerian)
}

/// [`one_process`] with the particles moving by `transport`.
fn moving_one_process<const D: usize>(case: &Case<D>, transport: Transport<D>) -> Simulation<D> {
    Simulation::new(
        case.cloud.clone(),
        case.states.clone(),
        case.options,
        transport,
    )
    .unwrap()
}

/// The single-process run of `case`, at its end.
fn single<const D: usize>(case: &Case<D>) -> Simulation<D> {
    moving_single(case, Transport::Eulerian)
}

/// [`single`] with the particles moving by `transport`.
fn moving_single<const D: usize>(case: &Case<D>, transport: Transport<D>) -> Simulation<D> {
    let mut sim = moving_one_process(case, transport);
    sim.run_until(case.t_end, case.cfl, |_| {}).unwrap();
    sim
}

/// A run on several ranks, at its end.
struct Distributed<const D: usize> {
    /// The states of the whole cloud, gathered on rank 0.
    states: Vec<State<D>>,
    /// Each rank's halo.
    halos: Vec<Halo>,
    /// The conserved totals each rank got by reduction.
    totals: Vec<Totals<D>>,
    /// The particles that left each rank, and the times the curve was cut again.
    moves: Vec<(usize, usize)>,
}

/// The share of `ranks` of `case` moving by `transport`.
fn rank_simulation<const D: usize>(
    case: &Case<D>,
    transport: Transport<D>,
    ranks: &ThreadRanks,
) -> RankSimulation<D> {
    RankSimulation::with_transport(&case.cloud, &case.states, case.options, transport, ranks)
        .unwrap()
}

/// The run of `case` on `size` ranks.
fn distributed<const D: usize>(case: &Case<D>, size: usize) -> Distributed<D> {
    moving_distributed(case, size, Transport::Eulerian, sphmls::parallel::REBALANCE)
}

/// [`distributed`] with the particles moving by `transport`, the curve cut
/// again above the imbalance `rebalance`.
fn moving_distributed<const D: usize>(
    case: &Case<D>,
    size: usize,
    transport: Transport<D>,
    rebalance: f64,
) -> Distributed<D> {
    let results = on_thread_ranks(size, |ranks| {
        let mut sim = rank_simulation(case, transport.clone(), &ranks);
        sim.rebalance(rebalance).unwrap();
        sim.run_until(case.t_end, case.cfl, &ranks).unwrap();
        let totals = sim.totals(&ranks);
        let moves = (sim.migrated, sim.rebalanced);
        (sim.gather_states(&ranks), sim.halo().clone(), totals, moves)
    });
    let mut run = Distributed {
        states: Vec::new(),
        halos: Vec::new(),
        totals: Vec::new(),
        moves: Vec::new(),
    };
    for (states, halo, totals, moves) in results {
        run.states.extend(states.into_iter().flatten());
        run.halos.push(halo);
        run.totals.push(totals);
        run.moves.push(moves);
    }
    run
}

/// The totals' components as one list.
fn components<const D: usize>(t: &Totals<D>) -> Vec<f64> {
    [t.mass, t.energy, t.volume]
        .into_iter()
        .chain(t.momentum)
        .collect()
}

#[test]
fn two_and_four_ranks_equal_one_process_bit_for_bit_2d_euler() {
    let case = vortex_2d(40);
    let reference = single(&case).states;
    assert!(
        compare(&reference, &case.states).0 > 1e-3,
        "the run moves the state"
    );
    for size in [2, 4] {
        let run = distributed(&case, size);
        let (worst, bitwise) = compare(&reference, &run.states);
        let copies: Vec<usize> = run.halos.iter().map(Halo::copies).collect();
        println!(
            "2D vortex, {size} ranks: max relative difference {worst:e}, halo copies {copies:?}"
        );
        assert!(bitwise, "{size} ranks differ by {worst:e}");
        for halo in &run.halos {
            assert_real_halo(halo, case.cloud.len());
        }
    }
}

#[test]
fn two_ranks_equal_one_process_bit_for_bit_3d_navier_stokes() {
    let case = taylor_green_3d(TGV_N);
    let reference = single(&case).states;
    let run = distributed(&case, 2);
    for halo in &run.halos {
        assert_real_halo(halo, case.cloud.len());
    }
    let (worst, bitwise) = compare(&reference, &run.states);
    println!("3D Taylor-Green, 2 ranks: max relative difference {worst:e}");
    assert!(bitwise, "2 ranks differ by {worst:e}");
}

/// The Taylor-Green case with the scheme of tgv-3d's default reading: the
/// cubic basis (sigma 1.5 for its neighbours), the low-Mach flux, the jump
/// damping, the conservative reconstruction and the symmetric area, a
/// few steps.
fn taylor_green_3d_cubic() -> Case<3> {
    let base = taylor_green_3d(TGV_N);
    let cloud = Cloud::jittered(base.cloud.domain.clone(), [TGV_N; 3], 1.5, 0.2, 5).unwrap();
    Case {
        cloud,
        options: SchemeOptions {
            degree: 3,
            riemann: RiemannSolver::RusanovLowMach,
            jump_damping: 0.1,
            reconstruction: Reconstruction::Conservative,
            area: AreaForm::Symmetric,
            ..base.options
        },
        t_end: 0.02,
        ..base
    }
}

#[test]
fn two_ranks_equal_one_process_bit_for_bit_3d_cubic_low_mach_jump_damping() {
    let case = taylor_green_3d_cubic();
    let reference = single(&case);
    let grads = velocity_gradients(&reference);
    let stats = FlowStatistics::with_gradients(&reference, &grads);
    let ranks = on_thread_ranks(2, |ranks| {
        let mut sim = rank_simulation(&case, Transport::Eulerian, &ranks);
        sim.run_until(case.t_end, case.cfl, &ranks).unwrap();
        let own = sim.velocity_gradients(&ranks);
        let same = sim.owned().global.iter().zip(&own).all(|(&g, a)| {
            let bits =
                |t: &[[f64; 3]; 3]| t.concat().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            bits(a) == bits(&grads[g])
        });
        let stats = sim.flow_statistics(&own, &ranks);
        (sim.gather_states(&ranks), same, stats)
    });
    let states: Vec<State<3>> = ranks
        .iter()
        .flat_map(|r| r.0.clone().into_iter().flatten())
        .collect();
    let (worst, bitwise) = compare(&reference.states, &states);
    println!(
        "3D Taylor-Green, cubic low-Mach jump damping, 2 ranks: max relative difference {worst:e}"
    );
    assert!(bitwise, "2 ranks differ by {worst:e}");
    assert!(ranks.iter().all(|r| r.1), "the owned gradients differ");
    for (_, _, s) in &ranks {
        let (a, b) = (format!("{stats:?}"), format!("{s:?}"));
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * x.abs().max(y.abs());
        let pairs = [
            (stats.kinetic_energy, s.kinetic_energy),
            (stats.enstrophy, s.enstrophy),
            (stats.viscous_dissipation, s.viscous_dissipation),
            (stats.pressure_dilatation, s.pressure_dilatation),
            (stats.u_rms, s.u_rms),
            (stats.density_rms, s.density_rms),
            (stats.temperature_rms, s.temperature_rms),
        ];
        assert!(pairs.iter().all(|&(x, y)| close(x, y)), "{a} vs {b}");
        assert_eq!(stats.max_mach, s.max_mach);
    }
}

#[test]
fn totals_by_reduction_equal_one_process_to_round_off() {
    let case = vortex_2d(24);
    let reference = components(&single(&case).totals());
    for size in [2, 3] {
        let run = distributed(&case, size);
        // Every rank has the same reduction, bit for bit.
        assert!(run.totals.windows(2).all(|w| w[0] == w[1]), "{size} ranks");
        for (x, y) in reference.iter().zip(components(&run.totals[0])) {
            // Sums in another order: equal to a few roundings of the sum.
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(1.0),
                "{size} ranks: {x} vs {y}"
            );
        }
    }
}

#[test]
fn one_rank_is_the_single_process_run() {
    let case = vortex_2d(20);
    let mut sim = RankSimulation::new(&case.cloud, &case.states, case.options, &Alone).unwrap();
    sim.run_until(case.t_end, case.cfl, &Alone).unwrap();
    assert_eq!(sim.halo().copies(), 0);
    let (worst, bitwise) = compare(&single(&case).states, &sim.gather_states(&Alone).unwrap());
    assert!(bitwise, "differs by {worst:e}");
}

#[test]
fn more_ranks_than_particles_is_a_one_line_error() {
    let case = vortex_2d(8);
    let ranks = ThreadRanks::all(65).into_iter().next().unwrap();
    let err = RankSimulation::new(&case.cloud, &case.states, case.options, &ranks)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("ranks") && err.contains("64 particles") && !err.contains('\n'),
        "{err}"
    );
}

#[test]
fn the_conservative_area_is_refused_on_several_ranks() {
    let mut case = vortex_2d(16);
    case.options.area = sphmls::AreaForm::Conservative;
    let ranks = ThreadRanks::all(2).into_iter().next().unwrap();
    let err = RankSimulation::new(&case.cloud, &case.states, case.options, &ranks)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("conservative"), "{err}");
}

#[test]
fn a_non_physical_state_on_one_rank_fails_the_step_on_every_rank_as_in_one_process() {
    let case = vortex_2d(24);
    // Fifty times the CFL step: the first stage leaves the physical range.
    let mut sim = one_process(&case);
    let dt = 50.0 * sim.stable_dt(case.cfl);
    let expected = sim.step(dt).unwrap_err().to_string();
    let case = &case;
    let errors = on_thread_ranks(2, |ranks| {
        let mut sim = RankSimulation::new(&case.cloud, &case.states, case.options, &ranks).unwrap();
        sim.step(dt, &ranks).unwrap_err().to_string()
    });
    // The owner of the first bad particle names it as one process does; the
    // other rank points to it.
    assert_eq!(
        errors.iter().filter(|e| **e == expected).count(),
        1,
        "{errors:?}"
    );
    assert!(
        errors.iter().any(|e| e.contains("another rank")),
        "{errors:?}"
    );
    assert!(errors.iter().all(|e| !e.contains('\n')), "{errors:?}");
}

#[test]
fn lagrangian_runs_with_migration_equal_one_process_bit_for_bit_2d() {
    let case = lagrangian_vortex_2d();
    let reference = moving_single(&case, Transport::Lagrangian);
    let moved = reference
        .cloud
        .x
        .iter()
        .zip(&case.cloud.x)
        .map(|(a, b)| {
            let s = case.cloud.domain.separation(b, a);
            s[0].hypot(s[1])
        })
        .fold(0.0, f64::max);
    println!(
        "2D Lagrangian vortex, {} steps: particles moved up to {moved:.3}",
        reference.steps
    );
    for size in [2, 3] {
        let run = moving_distributed(&case, size, Transport::Lagrangian, 0.1);
        let (worst, bitwise) = compare(&reference.states, &run.states);
        println!(
            "2D Lagrangian vortex, {size} ranks: max relative difference {worst:e}, \
             (left, cuts) per rank {:?}",
            run.moves
        );
        assert!(bitwise, "{size} ranks differ by {worst:e}");
        assert!(
            run.moves.iter().all(|&(left, _)| left > 0),
            "particles left every rank: {:?}",
            run.moves
        );
        // Each rank's halo, gathered by cells around its moved particles, is
        // exactly the halo of its own on the whole moved cloud.
        let neighbours = Neighbours::search_cells(&reference.cloud).unwrap();
        for halo in &run.halos {
            assert_real_halo(halo, case.cloud.len());
            let mut owned = vec![false; case.cloud.len()];
            for (&g, &o) in halo.particles.iter().zip(&halo.owned) {
                owned[g] = o;
            }
            assert_eq!(*halo, Halo::new(&neighbours, &owned), "{size} ranks");
        }
    }
}

#[test]
fn cutting_the_curve_again_every_step_changes_no_bit() {
    let case = lagrangian_vortex_2d();
    let reference = moving_single(&case, Transport::Lagrangian).states;
    // Threshold 0: any imbalance at all cuts again, so every step does.
    let run = moving_distributed(&case, 3, Transport::Lagrangian, 0.0);
    let (worst, bitwise) = compare(&reference, &run.states);
    println!("3 ranks, cut every step: {:?}", run.moves);
    assert!(bitwise, "differs by {worst:e}");
    assert!(
        run.moves.iter().all(|&(_, cuts)| cuts > 0),
        "{:?}",
        run.moves
    );
}

#[test]
fn bad_rebalance_threshold_and_shifting_are_one_line_errors() {
    let case = vortex_2d(12);
    let mut sim = RankSimulation::new(&case.cloud, &case.states, case.options, &Alone).unwrap();
    let err = sim.rebalance(f64::NAN).unwrap_err().to_string();
    assert!(err.contains("rebalance") && !err.contains('\n'), "{err}");
    let shifted = Transport::Shifted { coefficient: 0.01 };
    let err =
        RankSimulation::with_transport(&case.cloud, &case.states, case.options, shifted, &Alone)
            .err()
            .unwrap()
            .to_string();
    assert!(err.contains("shift") && !err.contains('\n'), "{err}");
}

/// The checkpoint of `case` run on `size` ranks for `steps` steps toward
/// its end, gathered on rank 0, through its file format.
fn checkpoint_after<const D: usize>(
    case: &Case<D>,
    transport: Transport<D>,
    size: usize,
    steps: usize,
) -> Checkpoint<D> {
    let saved = on_thread_ranks(size, |ranks| {
        let mut sim = rank_simulation(case, transport.clone(), &ranks);
        let mut bytes = None;
        sim.advance_until(case.t_end, case.cfl, &ranks, |sim| {
            if sim.steps < steps {
                return ControlFlow::Continue(());
            }
            bytes = sim
                .checkpoint("case", vec![1.5], &ranks)
                .map(|c| c.to_bytes());
            ControlFlow::Break(())
        })
        .unwrap();
        bytes
    });
    assert!(saved[1..].iter().all(Option::is_none), "rank 0 only");
    Checkpoint::from_bytes(saved[0].as_ref().unwrap()).unwrap()
}

/// The run resumed from `checkpoint` on `size` ranks, to the end of `case`:
/// its checkpoint there.
fn resumed<const D: usize>(
    checkpoint: &Checkpoint<D>,
    case: &Case<D>,
    transport: Transport<D>,
    size: usize,
) -> Checkpoint<D> {
    let ends = on_thread_ranks(size, |ranks| {
        let mut sim =
            RankSimulation::resume(checkpoint, case.options, transport.clone(), &ranks).unwrap();
        sim.run_until(case.t_end, case.cfl, &ranks).unwrap();
        sim.checkpoint("case", vec![1.5], &ranks)
    });
    ends.into_iter().next().flatten().unwrap()
}

#[test]
fn a_two_rank_checkpoint_resumes_on_one_and_three_ranks_and_in_one_process_bit_for_bit() {
    for (name, case, transport) in [
        ("Lagrangian", lagrangian_vortex_2d(), Transport::Lagrangian),
        ("Eulerian", vortex_2d(24), Transport::Eulerian),
    ] {
        let reference = moving_single(&case, transport.clone());
        let expected = Checkpoint::of(&reference, "case", vec![1.5]);
        let half = reference.steps / 2;
        let saved = checkpoint_after(&case, transport.clone(), 2, half);
        assert_eq!((saved.steps, saved.extra.as_slice()), (half, &[1.5][..]));
        // In one process: Simulation::restore, as from its own checkpoint.
        let mut sim = moving_one_process(&case, transport.clone());
        let path = std::path::Path::new("two-rank checkpoint");
        saved.clone().restore_into(&mut sim, path).unwrap();
        sim.run_until(case.t_end, case.cfl, |_| {}).unwrap();
        let one_process = Checkpoint::of(&sim, "case", vec![1.5]);
        for (ranks, end) in [
            ("one process", one_process),
            ("1 rank", resumed(&saved, &case, transport.clone(), 1)),
            ("3 ranks", resumed(&saved, &case, transport.clone(), 3)),
        ] {
            let (worst, bitwise) = compare(&expected.states, &end.states);
            println!(
                "{name}: 2 ranks to step {half}, then {ranks}: max relative difference {worst:e}"
            );
            assert!(bitwise, "{name}, {ranks}: differs by {worst:e}");
            assert_eq!(end.cloud, expected.cloud, "{name}, {ranks}: the cloud");
            assert_eq!((end.time, end.steps), (expected.time, expected.steps));
        }
    }
}

#[test]
fn resuming_a_non_finite_time_is_a_one_line_error() {
    let case = vortex_2d(12);
    let sim = moving_one_process(&case, Transport::Eulerian);
    let mut saved = Checkpoint::of(&sim, "case", vec![]);
    saved.time = f64::NAN;
    let err = RankSimulation::resume(&saved, case.options, Transport::Eulerian, &Alone)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("time") && !err.contains('\n'), "{err}");
}
