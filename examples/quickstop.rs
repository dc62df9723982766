use brake_corner::model::Params;
use brake_corner::sim::{Simulation, SolverOptions};
fn main() {
    let rtol: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1e-9);
    let t0 = std::time::Instant::now();
    let mut sim: Simulation = Simulation::new(Params::paper(), SolverOptions { rtol, ..Default::default() }).unwrap();
    let stop = sim.run_to_standstill(30.0).unwrap();
    let el = t0.elapsed();
    println!("rtol {rtol:e} stop {:?} switches {} all {} stats {:?} wall {:?}", stop, sim.contact_switches(), sim.all_events(), sim.stats(), el);
    let log = sim.event_log();
    let times: Vec<String> = log.iter().filter(|e| e.kind.is_contact_switch()).map(|e| format!("{:.6}", e.time)).collect();
    std::fs::write(format!("/tmp/events_{rtol:e}.txt"), times.join("\n")).unwrap();
}
