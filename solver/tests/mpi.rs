//! The distributed run over MPI (feature `mpi`) against the single-process
//! one: `parallel.rs` with `MpiRanks` instead of threads. Run by `cargo
//! test --features mpi`, this binary starts itself again under `mpiexec -n
//! 2` (its own `mpiexec` run needs MPICH: Debian's `mpich`) and passes when
//! every rank does; rank 0 runs the single-process reference too, compares
//! the gathered states bit for bit and exits non-zero on a mismatch.

mod common;

use common::{
    assert_real_halo, compare, lagrangian_vortex_2d, taylor_green_3d, vortex_2d, Case, TGV_N,
};
use sphmls::checkpoint::Checkpoint;
use sphmls::parallel::{MpiRanks, RankSimulation, Ranks};
use sphmls::{Simulation, State, Transport};
use std::ops::ControlFlow;
use std::path::Path;
use std::process::{Command, ExitCode};

/// Set in the environment of the ranks this binary starts.
const CHILD: &str = "SPHMLS_MPI_TEST_RANK";

/// Ranks of the run.
const RANKS: usize = 2;

fn main() -> ExitCode {
    if std::env::var_os(CHILD).is_none() {
        return launch();
    }
    let universe = mpi::initialize().expect("MPI initialised once");
    let ranks = MpiRanks::new(universe.world());
    if ranks.size() != RANKS {
        eprintln!(
            "mpi test: run under mpiexec -n {RANKS}, not {}",
            ranks.size()
        );
        return ExitCode::FAILURE;
    }
    let vortex = check(
        "2D Euler vortex",
        &vortex_2d(40),
        Transport::Eulerian,
        &ranks,
    );
    let tgv = check(
        "3D Navier-Stokes Taylor-Green",
        &taylor_green_3d(TGV_N),
        Transport::Eulerian,
        &ranks,
    );
    let lagrangian = check(
        "2D Lagrangian vortex with migration",
        &lagrangian_vortex_2d(),
        Transport::Lagrangian,
        &ranks,
    );
    let resumed = check_resume(&lagrangian_vortex_2d(), &ranks);
    if vortex && tgv && lagrangian && resumed {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// Runs this binary under `mpiexec -n RANKS`; passes when it does.
fn launch() -> ExitCode {
    let exe = std::env::current_exe().expect("the test binary's path");
    println!("mpi test: mpiexec -n {RANKS} {}", exe.display());
    let status = Command::new("mpiexec")
        .args(["-n", &RANKS.to_string()])
        .arg(&exe)
        .env(CHILD, "1")
        .status();
    match status {
        Ok(s) if s.success() => ExitCode::SUCCESS,
        Ok(s) => {
            eprintln!("mpi test: mpiexec -n {RANKS} failed ({s})");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("mpi test: cannot start mpiexec ({e}): install MPICH (mpich)");
            ExitCode::FAILURE
        }
    }
}

/// The run of `case` on the MPI ranks against the single-process run, on
/// rank 0: whether the gathered states are equal bit for bit (true on the
/// other ranks), and, when the particles move, whether some left every rank.
fn check<const D: usize>(
    name: &str,
    case: &Case<D>,
    transport: Transport<D>,
    ranks: &MpiRanks,
) -> bool {
    let moves = transport.moves();
    let (cloud, states) = (&case.cloud, &case.states);
    let mut sim =
        RankSimulation::with_transport(cloud, states, case.options, transport.clone(), ranks)
            .expect("the case starts");
    assert_real_halo(sim.halo(), case.cloud.len());
    sim.run_until(case.t_end, case.cfl, ranks).expect("the run");
    let copies = sim.halo().copies();
    let fewest_left = ranks.min(sim.migrated as f64);
    let Some(states) = sim.gather_states(ranks) else {
        return true;
    };
    let (worst, bitwise) = compare(&single(case, transport), &states);
    let migrated = !moves || fewest_left > 0.0;
    let migration = if moves {
        format!(", at least {fewest_left} particles left each rank")
    } else {
        String::new()
    };
    println!(
        "{name}, {RANKS} MPI ranks, {} steps: max relative difference {worst:e} from one process, \
         {copies} halo copies on rank 0{migration}: {}",
        sim.steps,
        match (bitwise, migrated) {
            (true, true) => "bit-identical",
            (false, _) => "MISMATCH",
            (true, false) => "NO MIGRATION",
        }
    );
    bitwise && migrated
}

/// The Lagrangian `case` on the MPI ranks for half its steps, checkpointed
/// on rank 0 (through the file format) and resumed there in one process to
/// the end: whether that ends bit for bit as the uninterrupted
/// single-process run (true on the other ranks).
fn check_resume<const D: usize>(case: &Case<D>, ranks: &MpiRanks) -> bool {
    let reference = single_run(case, Transport::Lagrangian);
    let half = reference.steps / 2;
    let (cloud, states) = (&case.cloud, &case.states);
    let mut sim =
        RankSimulation::with_transport(cloud, states, case.options, Transport::Lagrangian, ranks)
            .expect("the case starts");
    let mut saved = None;
    sim.advance_until(case.t_end, case.cfl, ranks, |sim| {
        if sim.steps < half {
            return ControlFlow::Continue(());
        }
        saved = sim.checkpoint("lagrangian vortex", Vec::new(), ranks);
        ControlFlow::Break(())
    })
    .expect("the run");
    let Some(saved) = saved else {
        return true;
    };
    let saved = Checkpoint::from_bytes(&saved.to_bytes()).expect("the checkpoint reads back");
    let mut resumed = start(case, Transport::Lagrangian);
    saved
        .restore_into(&mut resumed, Path::new("gathered checkpoint"))
        .expect("the checkpoint fits");
    resumed
        .run_until(case.t_end, case.cfl, |_| {})
        .expect("the resumed run");
    let (worst, bitwise) = compare(&reference.states, &resumed.states);
    let same_cloud = resumed.cloud == reference.cloud;
    println!(
        "2D Lagrangian vortex, {RANKS} MPI ranks to step {half}, checkpoint gathered on rank 0, \
         resumed in one process to step {}: max relative difference {worst:e} from the \
         uninterrupted run: {}",
        resumed.steps,
        if bitwise && same_cloud {
            "bit-identical"
        } else {
            "MISMATCH"
        }
    );
    bitwise && same_cloud
}

/// The single-process simulation of `case`, at its start.
fn start<const D: usize>(case: &Case<D>, transport: Transport<D>) -> Simulation<D> {
    Simulation::new(
        case.cloud.clone(),
        case.states.clone(),
        case.options,
        transport,
    )
    .expect("the case starts")
}

/// The single-process run of `case`, at its end.
fn single_run<const D: usize>(case: &Case<D>, transport: Transport<D>) -> Simulation<D> {
    let mut sim = start(case, transport);
    sim.run_until(case.t_end, case.cfl, |_| {})
        .expect("the run");
    sim
}

/// The final states of the single-process run of `case`.
fn single<const D: usize>(case: &Case<D>, transport: Transport<D>) -> Vec<State<D>> {
    single_run(case, transport).states
}
