//! Order tracks of the engine's default stop: the resonances where docs/model.md §1 puts them.

use brake_corner::analysis::orders::{order_tracks, OrderConfig};
use brake_corner::analysis::stft::StftConfig;
use brake_corner::model::Params;
use brake_corner::numeric::max_or_nan;
use brake_corner::paper::TABLE_2_RPM;
use brake_corner::record::record_stop;
use brake_corner::sim::SolverOptions;

#[test]
fn order_2_peaks_near_635_and_order_3_near_445_rpm() {
    let rec = record_stop(Params::paper(), SolverOptions::default(), 2048.0).unwrap();
    let column = |n: &str| rec.column(n).unwrap();
    // A 1 s window: at 2048 Hz the paper's 4096 points smear order 5 wider than the 5 Hz band.
    let cfg = OrderConfig { stft: StftConfig { window_len: 2048, ..Default::default() }, ..Default::default() };
    let tracks = order_tracks(&column("time"), &column("T_norm"), &column("omega1"), &cfg).unwrap();
    let floor = cfg.separated_above_rpm(2048.0);
    let (rpm2, amp2) = tracks.peak(2, floor).unwrap();
    let (rpm3, _) = tracks.peak(3, floor).unwrap();
    println!("order 2 peak {amp2:.3} at {rpm2:.1} rev/min, order 3 peak at {rpm3:.1} rev/min");
    assert!((rpm2 - 635.0).abs() < 15.0, "order 2 peaks at {rpm2} rev/min");
    assert!((435.0..=455.0).contains(&rpm3), "order 3 peaks at {rpm3} rev/min");
    // The Table 2-style rows exist at both speeds, and order 2 dominates at 635 rev/min.
    let at_635 = tracks.amplitudes_at(TABLE_2_RPM[1]).unwrap();
    assert!(at_635[1] > 5.0 * max_or_nan(at_635.iter().enumerate().filter(|(i, _)| *i != 1).map(|(_, a)| *a)));
    println!("975 rev/min: {:?}\n635 rev/min: {at_635:?}", tracks.amplitudes_at(TABLE_2_RPM[0]).unwrap());
}
