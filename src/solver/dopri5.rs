//! Dormand–Prince 5(4) with Shampine's 4th-order dense output (Hairer, Nørsett & Wanner,
//! Solving ODEs I, II.5 and II.6). Kept as the cheap pair for loose tolerances and as the
//! cross-check of the 8th-order pair.

use super::{Attempt, Dense, Method, Tolerances};
use nalgebra::SVector;

#[derive(Clone, Debug)]
pub struct Dopri5<const N: usize> {
    k: [SVector<f64, N>; 7],
}

impl<const N: usize> Default for Dopri5<N> {
    fn default() -> Self {
        Dopri5 { k: [SVector::zeros(); 7] }
    }
}

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error coefficients: 5th-order weights minus the embedded 4th-order ones.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output coefficients.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

impl<const N: usize> Method<N> for Dopri5<N> {
    const ERROR_EXPONENT: f64 = 1.0 / 5.0;
    const NAME: &'static str = "Dormand-Prince 5(4)";
    const STAGES_PER_STEP: usize = 6;
    const DENSE_STAGES: usize = 0;

    fn attempt<F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>>(
        &mut self,
        f: &mut F,
        t0: f64,
        y0: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        h: f64,
        tol: &Tolerances<N>,
    ) -> Attempt<N> {
        let k = &mut self.k;
        k[0] = *f0;
        k[1] = f(t0 + C2 * h, &(y0 + k[0] * (h * A21)));
        k[2] = f(t0 + C3 * h, &(y0 + (k[0] * A31 + k[1] * A32) * h));
        k[3] = f(t0 + C4 * h, &(y0 + (k[0] * A41 + k[1] * A42 + k[2] * A43) * h));
        k[4] = f(t0 + C5 * h, &(y0 + (k[0] * A51 + k[1] * A52 + k[2] * A53 + k[3] * A54) * h));
        k[5] = f(t0 + h, &(y0 + (k[0] * A61 + k[1] * A62 + k[2] * A63 + k[3] * A64 + k[4] * A65) * h));
        let y1 = y0 + (k[0] * A71 + k[2] * A73 + k[3] * A74 + k[4] * A75 + k[5] * A76) * h;
        k[6] = f(t0 + h, &y1);
        let err = (k[0] * E1 + k[2] * E3 + k[3] * E4 + k[4] * E5 + k[5] * E6 + k[6] * E7) * h;
        Attempt { y1, f1: k[6], error: tol.scaled_norm(&err, y0, &y1) }
    }

    fn dense<F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>>(
        &mut self,
        _f: &mut F,
        t0: f64,
        y0: &SVector<f64, N>,
        h: f64,
        attempt: &Attempt<N>,
    ) -> Dense<N> {
        let k = &self.k;
        let r1 = attempt.y1 - y0;
        let r2 = k[0] * h - r1;
        let r3 = r1 - k[6] * h - r2;
        let r4 = (k[0] * D1 + k[2] * D3 + k[3] * D4 + k[4] * D5 + k[5] * D6 + k[6] * D7) * h;
        Dense::from_nested(t0, h, &[*y0, r1, r2, r3, r4])
    }
}
