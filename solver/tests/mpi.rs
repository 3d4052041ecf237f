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
use sphmls::parallel::{MpiRanks, RankSimulation, Ranks};
use sphmls::{Simulation, State, Transport};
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
    if vortex && tgv && lagrangian {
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

/// The final states of the single-process run of `case`.
fn single<const D: usize>(case: &Case<D>, transport: Transport<D>) -> Vec<State<D>> {
    let mut sim = Simulation::new(
        case.cloud.clone(),
        case.states.clone(),
        case.options,
        transport,
    )
    .expect("the case starts");
    sim.run_until(case.t_end, case.cfl, |_| {})
        .expect("the run");
    sim.states
}
