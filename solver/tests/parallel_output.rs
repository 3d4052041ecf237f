//! ParaView output of a distributed run ([`RankSimulation::write_pvtu`])
//! against the single-process `.vtu`, the ranks threads of this process.

mod common;

use common::lagrangian_vortex_2d;
use common::threads::on_thread_ranks;
use sphmls::parallel::RankSimulation;
use sphmls::{Simulation, Transport};

/// The `.pvtu` output of a Lagrangian run on 3 ranks, after migration: the
/// pieces together hold every particle once, each with the bits the
/// single-process `.vtu` file gives it, and the index lists the pieces and
/// declares their arrays.
#[test]
fn pvtu_pieces_hold_the_single_process_particles_bit_for_bit() {
    let case = lagrangian_vortex_2d();
    let dir = std::env::temp_dir().join(format!("sphmls-pvtu-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let index = dir.join("run-00001.pvtu");
    let mut reference = Simulation::new(
        case.cloud.clone(),
        case.states.clone(),
        case.options,
        Transport::Lagrangian,
    )
    .unwrap();
    reference.run_until(case.t_end, case.cfl, |_| {}).unwrap();
    sphmls::vtu::write_vtu(&dir.join("single.vtu"), &reference).unwrap();
    let migrated = on_thread_ranks(3, |ranks| {
        let (cloud, states) = (&case.cloud, &case.states);
        let mut sim = RankSimulation::with_transport(
            cloud,
            states,
            case.options,
            Transport::Lagrangian,
            &ranks,
        )
        .unwrap();
        sim.run_until(case.t_end, case.cfl, &ranks).unwrap();
        sim.write_pvtu(&index, &ranks).unwrap();
        sim.migrated
    });
    assert!(migrated.iter().all(|&m| m > 0), "{migrated:?}");

    let read = |name: &str| std::fs::read(dir.join(name)).unwrap();
    let arrays = [
        "volume",
        "h",
        "density",
        "velocity",
        "pressure",
        "temperature",
        "vorticity",
        "neighbours",
    ];
    let by_point = |file: &[u8]| {
        let array = |name| sphmls::vtu::read_array(file, name).unwrap().1.to_vec();
        let points = array("Points");
        let n = points.len() / 24;
        let fields: Vec<Vec<u8>> = arrays.iter().map(|a| array(a)).collect();
        (0..n)
            .map(|i| {
                let values: Vec<Vec<u8>> = fields
                    .iter()
                    .map(|f| {
                        let width = f.len() / n;
                        f[i * width..(i + 1) * width].to_vec()
                    })
                    .collect();
                (points[24 * i..24 * (i + 1)].to_vec(), values)
            })
            .collect::<Vec<_>>()
    };
    let single = by_point(&read("single.vtu"));
    let mut pieces = Vec::new();
    for rank in 0..3 {
        pieces.extend(by_point(&read(&format!("run-00001_{rank}.vtu"))));
    }
    let text = String::from_utf8(read("run-00001.pvtu")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(pieces.len(), single.len(), "every particle once");
    let mut single = single;
    single.sort();
    pieces.sort();
    assert!(
        single == pieces,
        "the pieces' particles differ from one process's"
    );
    for rank in 0..3 {
        assert!(text.contains(&format!("<Piece Source=\"run-00001_{rank}.vtu\"/>")));
    }
    for name in arrays.iter().chain(&["Points"]) {
        assert!(
            text.contains(&format!("Name=\"{name}\"")),
            "{name} declared"
        );
    }
}
