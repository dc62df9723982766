//! Dormand–Prince 8(5,3) — Hairer's DOP853 — with its 7th-order dense output (Hairer, Nørsett &
//! Wanner, Solving ODEs I, 2nd ed., II.5 and II.6; Dormand & Prince 1980; the coefficients are
//! those of Hairer & Wanner's `dop853.f`, 1996 version, read from a mirror of that file and
//! compared digit for digit with scipy's `integrate/_ivp/dop853_coefficients.py`).
//!
//! Work per step: an attempt evaluates 12 stages (stage 1 is the previous step's last, FSAL;
//! stage 13 = f(t0 + h, y1) is returned as `f1`). The dense output of an accepted step costs
//! [`DENSE_EXTRA_STAGES`] = 3 further evaluations (stages 14–16), made in [`Method::dense`],
//! which the integrator's `STAGES_PER_STEP` count does not include.
//!
//! The error estimate is Hairer's combination of the 5th-order and the 3rd-order embedded
//! solutions; it behaves like O(h^8) for small h, hence the step-size exponent 1/8.

// The coefficients are written with every digit of dop853.f, so that they can be compared
// with it line by line; the literals round to the same f64 either way.
#![allow(clippy::excessive_precision)]

use super::{Attempt, Dense, Method, Tolerances};
use nalgebra::SVector;

/// Right-hand side evaluations made by [`Method::dense`] of [`Dop853`] (stages 14–16), on top of
/// the `STAGES_PER_STEP` = 12 of each attempt.
pub const DENSE_EXTRA_STAGES: usize = 3;

/// Number of stages including the FSAL stage 13 and the dense-output stages 14–16.
const STAGES: usize = 16;

#[derive(Clone, Debug)]
pub struct Dop853<const N: usize> {
    /// k[i] is stage i + 1 in Hairer's numbering; k[12] = f(t0 + h, y1).
    k: [SVector<f64, N>; STAGES],
}

impl<const N: usize> Default for Dop853<N> {
    fn default() -> Self {
        Dop853 { k: [SVector::zeros(); STAGES] }
    }
}

// The tableau. A row `A<i>` lists the nonzero a_{i,j} of Hairer's stage i (1-based) as pairs
// (j − 1, a_{i,j}), i.e. indexed by the 0-based slot in `Dop853::k`; `C[i − 1]` is c_i.
// Stage 13 is at c = 1 with a_{13,j} = b_j (first same as last).

const C: [f64; STAGES] = [
    0.0,
    0.526001519587677318785587544488e-1,
    0.789002279381515978178381316732e-1,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778,
];

const A2: [(usize, f64); 1] = [(0, 5.26001519587677318785587544488e-2)];
const A3: [(usize, f64); 2] = [(0, 1.97250569845378994544595329183e-2), (1, 5.91751709536136983633785987549e-2)];
const A4: [(usize, f64); 2] = [(0, 2.95875854768068491816892993775e-2), (2, 8.87627564304205475450678981324e-2)];
const A5: [(usize, f64); 3] = [
    (0, 2.41365134159266685502369798665e-1),
    (2, -8.84549479328286085344864962717e-1),
    (3, 9.24834003261792003115737966543e-1),
];
const A6: [(usize, f64); 3] = [
    (0, 3.7037037037037037037037037037e-2),
    (3, 1.70828608729473871279604482173e-1),
    (4, 1.25467687566822425016691814123e-1),
];
const A7: [(usize, f64); 4] = [
    (0, 3.7109375e-2),
    (3, 1.70252211019544039314978060272e-1),
    (4, 6.02165389804559606850219397283e-2),
    (5, -1.7578125e-2),
];
const A8: [(usize, f64); 5] = [
    (0, 3.70920001185047927108779319836e-2),
    (3, 1.70383925712239993810214054705e-1),
    (4, 1.07262030446373284651809199168e-1),
    (5, -1.53194377486244017527936158236e-2),
    (6, 8.27378916381402288758473766002e-3),
];
const A9: [(usize, f64); 6] = [
    (0, 6.24110958716075717114429577812e-1),
    (3, -3.36089262944694129406857109825),
    (4, -8.68219346841726006818189891453e-1),
    (5, 2.75920996994467083049415600797e1),
    (6, 2.01540675504778934086186788979e1),
    (7, -4.34898841810699588477366255144e1),
];
const A10: [(usize, f64); 7] = [
    (0, 4.77662536438264365890433908527e-1),
    (3, -2.48811461997166764192642586468),
    (4, -5.90290826836842996371446475743e-1),
    (5, 2.12300514481811942347288949897e1),
    (6, 1.52792336328824235832596922938e1),
    (7, -3.32882109689848629194453265587e1),
    (8, -2.03312017085086261358222928593e-2),
];
const A11: [(usize, f64); 8] = [
    (0, -9.3714243008598732571704021658e-1),
    (3, 5.18637242884406370830023853209),
    (4, 1.09143734899672957818500254654),
    (5, -8.14978701074692612513997267357),
    (6, -1.85200656599969598641566180701e1),
    (7, 2.27394870993505042818970056734e1),
    (8, 2.49360555267965238987089396762),
    (9, -3.0467644718982195003823669022),
];
const A12: [(usize, f64); 9] = [
    (0, 2.27331014751653820792359768449),
    (3, -1.05344954667372501984066689879e1),
    (4, -2.00087205822486249909675718444),
    (5, -1.79589318631187989172765950534e1),
    (6, 2.79488845294199600508499808837e1),
    (7, -2.85899827713502369474065508674),
    (8, -8.87285693353062954433549289258),
    (9, 1.23605671757943030647266201528e1),
    (10, 6.43392746015763530355970484046e-1),
];
/// The 8th-order weights b_j (= a_{13,j}).
const B: [(usize, f64); 8] = [
    (0, 5.42937341165687622380535766363e-2),
    (5, 4.45031289275240888144113950566),
    (6, 1.89151789931450038304281599044),
    (7, -5.8012039600105847814672114227),
    (8, 3.1116436695781989440891606237e-1),
    (9, -1.52160949662516078556178806805e-1),
    (10, 2.01365400804030348374776537501e-1),
    (11, 4.47106157277725905176885569043e-2),
];
// Dense-output stages 14–16.
const A14: [(usize, f64); 8] = [
    (0, 5.61675022830479523392909219681e-2),
    (6, 2.53500210216624811088794765333e-1),
    (7, -2.46239037470802489917441475441e-1),
    (8, -1.24191423263816360469010140626e-1),
    (9, 1.5329179827876569731206322685e-1),
    (10, 8.20105229563468988491666602057e-3),
    (11, 7.56789766054569976138603589584e-3),
    (12, -8.298e-3),
];
const A15: [(usize, f64); 8] = [
    (0, 3.18346481635021405060768473261e-2),
    (5, 2.83009096723667755288322961402e-2),
    (6, 5.35419883074385676223797384372e-2),
    (7, -5.49237485713909884646569340306e-2),
    (10, -1.08347328697249322858509316994e-4),
    (11, 3.82571090835658412954920192323e-4),
    (12, -3.40465008687404560802977114492e-4),
    (13, 1.41312443674632500278074618366e-1),
];
const A16: [(usize, f64); 8] = [
    (0, -4.28896301583791923408573538692e-1),
    (5, -4.69762141536116384314449447206),
    (6, 7.68342119606259904184240953878),
    (7, 4.06898981839711007970213554331),
    (8, 3.56727187455281109270669543021e-1),
    (12, -1.39902416515901462129418009734e-3),
    (13, 2.9475147891527723389556272149),
    (14, -9.15095847217987001081870187138),
];

/// The 3rd-order embedded weights (Hairer's bhh1, bhh2, bhh3): e3 = Σ b_j k_j − Σ bhh_j k_j.
const BHH: [(usize, f64); 3] = [
    (0, 0.244094488188976377952755905512),
    (8, 0.733846688281611857341361741547),
    (11, 0.220588235294117647058823529412e-1),
];
/// b_j minus the 5th-order embedded weights (Hairer's er1, er6 … er12): e5 = Σ er_j k_j.
const ER: [(usize, f64); 8] = [
    (0, 0.1312004499419488073250102996e-1),
    (5, -0.1225156446376204440720569753e1),
    (6, -0.4957589496572501915214079952),
    (7, 0.1664377182454986536961530415e1),
    (8, -0.3503288487499736816886487290),
    (9, 0.3341791187130174790297318841),
    (10, 0.8192320648511571246570742613e-1),
    (11, -0.2235530786388629525884427845e-1),
];

// Dense output: the nested-form vectors r4 … r7 of contd8 are h·Σ d_{m,j} k_j (Hairer's d4j …
// d7j) over stages 1, 6–16.
const D4: [(usize, f64); 12] = [
    (0, -0.84289382761090128651353491142e1),
    (5, 0.56671495351937776962531783590),
    (6, -0.30689499459498916912797304727e1),
    (7, 0.23846676565120698287728149680e1),
    (8, 0.21170345824450282767155149946e1),
    (9, -0.87139158377797299206789907490),
    (10, 0.22404374302607882758541771650e1),
    (11, 0.63157877876946881815570249290),
    (12, -0.88990336451333310820698117400e-1),
    (13, 0.18148505520854727256656404962e2),
    (14, -0.91946323924783554000451984436e1),
    (15, -0.44360363875948939664310572000e1),
];
const D5: [(usize, f64); 12] = [
    (0, 0.10427508642579134603413151009e2),
    (5, 0.24228349177525818288430175319e3),
    (6, 0.16520045171727028198505394887e3),
    (7, -0.37454675472269020279518312152e3),
    (8, -0.22113666853125306036270938578e2),
    (9, 0.77334326684722638389603898808e1),
    (10, -0.30674084731089398182061213626e2),
    (11, -0.93321305264302278729567221706e1),
    (12, 0.15697238121770843886131091075e2),
    (13, -0.31139403219565177677282850411e2),
    (14, -0.93529243588444783865713862664e1),
    (15, 0.35816841486394083752465898540e2),
];
const D6: [(usize, f64); 12] = [
    (0, 0.19985053242002433820987653617e2),
    (5, -0.38703730874935176555105901742e3),
    (6, -0.18917813819516756882830838328e3),
    (7, 0.52780815920542364900561016686e3),
    (8, -0.11573902539959630126141871134e2),
    (9, 0.68812326946963000169666922661e1),
    (10, -0.10006050966910838403183860980e1),
    (11, 0.77771377980534432092869265740),
    (12, -0.27782057523535084065932004339e1),
    (13, -0.60196695231264120758267380846e2),
    (14, 0.84320405506677161018159903784e2),
    (15, 0.11992291136182789328035130030e2),
];
const D7: [(usize, f64); 12] = [
    (0, -0.25693933462703749003312586129e2),
    (5, -0.15418974869023643374053993627e3),
    (6, -0.23152937917604549567536039109e3),
    (7, 0.35763911791061412378285349910e3),
    (8, 0.93405324183624310003907691704e2),
    (9, -0.37458323136451633156875139351e2),
    (10, 0.10409964950896230045147246184e3),
    (11, 0.29840293426660503123344363579e2),
    (12, -0.43533456590011143754432175058e2),
    (13, 0.96324553959188282948394950600e2),
    (14, -0.39177261675615439165231486172e2),
    (15, -0.14972683625798562581422125276e3),
];

/// Σ coef·k[slot] over one coefficient row (a fixed-length array, so the loop unrolls).
#[inline(always)]
fn combine<const N: usize, const M: usize>(k: &[SVector<f64, N>; STAGES], row: &[(usize, f64); M]) -> SVector<f64, N> {
    let mut sum = SVector::<f64, N>::zeros();
    for &(slot, coef) in row {
        sum += k[slot] * coef;
    }
    sum
}

impl<const N: usize> Method<N> for Dop853<N> {
    const ERROR_EXPONENT: f64 = 1.0 / 8.0;
    const NAME: &'static str = "Dormand-Prince 8(5,3)";
    const STAGES_PER_STEP: usize = 12;
    const DENSE_STAGES: usize = DENSE_EXTRA_STAGES;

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
        k[1] = f(t0 + C[1] * h, &(y0 + combine(k, &A2) * h));
        k[2] = f(t0 + C[2] * h, &(y0 + combine(k, &A3) * h));
        k[3] = f(t0 + C[3] * h, &(y0 + combine(k, &A4) * h));
        k[4] = f(t0 + C[4] * h, &(y0 + combine(k, &A5) * h));
        k[5] = f(t0 + C[5] * h, &(y0 + combine(k, &A6) * h));
        k[6] = f(t0 + C[6] * h, &(y0 + combine(k, &A7) * h));
        k[7] = f(t0 + C[7] * h, &(y0 + combine(k, &A8) * h));
        k[8] = f(t0 + C[8] * h, &(y0 + combine(k, &A9) * h));
        k[9] = f(t0 + C[9] * h, &(y0 + combine(k, &A10) * h));
        k[10] = f(t0 + C[10] * h, &(y0 + combine(k, &A11) * h));
        let t1 = t0 + h;
        k[11] = f(t1, &(y0 + combine(k, &A12) * h));
        let slope = combine(k, &B);
        let y1 = y0 + slope * h;

        // Hairer's estimate: with s5 = Σ(e5_i/sc_i)², s3 = Σ(e3_i/sc_i)² (e5, e3 without the
        // factor h), err = |h|·s5/√(N·(s5 + 0.01·s3)). For small h, e5 = O(h^5) and e3 = O(h^3),
        // so err = O(h^8).
        let e5 = combine(k, &ER);
        let e3 = slope - combine(k, &BHH);
        let (mut s5, mut s3) = (0.0, 0.0);
        for i in 0..N {
            let sc = tol.atol[i] + tol.rtol * y0[i].abs().max(y1[i].abs());
            s5 += (e5[i] / sc).powi(2);
            s3 += (e3[i] / sc).powi(2);
        }
        let mut deno = s5 + 0.01 * s3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        let error = h.abs() * s5 * (1.0 / (N as f64 * deno)).sqrt();

        k[12] = f(t1, &y1);
        Attempt { y1, f1: k[12], error }
    }

    /// Hairer's contd8 dense output of order 7; evaluates f three more times (stages 14–16,
    /// [`DENSE_EXTRA_STAGES`]). Must follow the `attempt` it describes.
    fn dense<F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>>(
        &mut self,
        f: &mut F,
        t0: f64,
        y0: &SVector<f64, N>,
        h: f64,
        attempt: &Attempt<N>,
    ) -> Dense<N> {
        let k = &mut self.k;
        k[13] = f(t0 + C[13] * h, &(y0 + combine(k, &A14) * h));
        k[14] = f(t0 + C[14] * h, &(y0 + combine(k, &A15) * h));
        k[15] = f(t0 + C[15] * h, &(y0 + combine(k, &A16) * h));
        let r1 = attempt.y1 - y0;
        let r2 = k[0] * h - r1;
        let r3 = r1 - attempt.f1 * h - r2;
        let r4 = combine(k, &D4) * h;
        let r5 = combine(k, &D5) * h;
        let r6 = combine(k, &D6) * h;
        let r7 = combine(k, &D7) * h;
        Dense::from_nested(t0, h, &[*y0, r1, r2, r3, r4, r5, r6, r7])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::max_or_nan;

    // ---- The tableau as dense matrices ------------------------------------------------------

    /// Every stage row (Hairer's stage number, its nonzero a_{i,j}); stage 13 is the b row.
    fn rows() -> Vec<(usize, &'static [(usize, f64)])> {
        vec![
            (2, &A2[..]),
            (3, &A3[..]),
            (4, &A4[..]),
            (5, &A5[..]),
            (6, &A6[..]),
            (7, &A7[..]),
            (8, &A8[..]),
            (9, &A9[..]),
            (10, &A10[..]),
            (11, &A11[..]),
            (12, &A12[..]),
            (13, &B[..]),
            (14, &A14[..]),
            (15, &A15[..]),
            (16, &A16[..]),
        ]
    }

    fn dense_matrix() -> [[f64; STAGES]; STAGES] {
        let mut a = [[0.0; STAGES]; STAGES];
        for (stage, row) in rows() {
            for &(j, v) in row {
                assert!(j + 1 < stage, "stage {stage} uses stage {} (not explicit)", j + 1);
                a[stage - 1][j] = v;
            }
        }
        a
    }

    fn weights(row: &[(usize, f64)]) -> [f64; STAGES] {
        let mut w = [0.0; STAGES];
        for &(j, v) in row {
            w[j] = v;
        }
        w
    }

    #[test]
    fn row_sums_are_the_nodes() {
        for (stage, row) in rows() {
            let sum: f64 = row.iter().map(|p| p.1).sum();
            let size: f64 = row.iter().map(|p| p.1.abs()).sum();
            // Each coefficient carries a rounding of half an ulp, so the attainable agreement
            // grows with Σ|a_ij| (≈ 116 for stage 9): 1e-15 absolute or 4 ulps of that size.
            let bound = 1e-15_f64.max(4.0 * f64::EPSILON * size);
            let c = C[stage - 1];
            assert!((sum - c).abs() <= bound, "stage {stage}: Σa = {sum:.17} vs c = {c:.17} (bound {bound:e})");
        }
        assert_eq!(C[11], 1.0);
        assert_eq!(C[12], 1.0);
    }

    // ---- Order conditions over rooted trees -------------------------------------------------

    /// A rooted tree as its ordered list of subtrees (plane trees: repeated shapes are harmless,
    /// they only repeat a condition).
    #[derive(Clone, Debug)]
    struct Tree(Vec<Tree>);

    impl Tree {
        fn order(&self) -> usize {
            1 + self.0.iter().map(Tree::order).sum::<usize>()
        }
        /// γ(t) = |t|·Π γ(subtrees): the exact solution's weight is 1/γ.
        fn gamma(&self) -> f64 {
            self.order() as f64 * self.0.iter().map(Tree::gamma).product::<f64>()
        }
        /// Φ_i(t) = Π over subtrees u of Σ_j a_ij Φ_j(u), for every stage i.
        fn phi(&self, a: &[[f64; STAGES]; STAGES]) -> [f64; STAGES] {
            let mut phi = [1.0; STAGES];
            for sub in &self.0 {
                let inner = sub.phi(a);
                for i in 0..STAGES {
                    phi[i] *= (0..STAGES).map(|j| a[i][j] * inner[j]).sum::<f64>();
                }
            }
            phi
        }
    }

    fn trees(order: usize) -> Vec<Tree> {
        forests(order - 1).into_iter().map(Tree).collect()
    }

    /// Ordered lists of trees with orders summing to `total`.
    fn forests(total: usize) -> Vec<Vec<Tree>> {
        if total == 0 {
            return vec![Vec::new()];
        }
        let mut out = Vec::new();
        for first in 1..=total {
            for t in trees(first) {
                for rest in forests(total - first) {
                    let mut forest = vec![t.clone()];
                    forest.extend(rest);
                    out.push(forest);
                }
            }
        }
        out
    }

    /// Largest |Σ w_i Φ_i(t) − θ^|t|/γ(t)| over the trees of one order.
    fn worst_residual(w: &[f64; STAGES], theta: f64, order: usize, a: &[[f64; STAGES]; STAGES]) -> f64 {
        max_or_nan(trees(order).iter().map(|t| {
            let phi = t.phi(a);
            let got: f64 = (0..STAGES).map(|i| w[i] * phi[i]).sum();
            (got - theta.powi(order as i32) / t.gamma()).abs()
        }))
    }

    #[test]
    fn weights_satisfy_order_conditions() {
        let a = dense_matrix();
        let b = weights(&B);
        // Quadrature conditions Σ b c^(q−1) = 1/q, q = 1 … 8 (the bushy trees) and two
        // tree conditions written out, besides all trees below.
        for q in 1..=8 {
            let s: f64 = (0..STAGES).map(|i| b[i] * C[i].powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-14, "Σ b c^{} = {s}", q - 1);
        }
        let ac: Vec<f64> = (0..STAGES).map(|i| (0..STAGES).map(|j| a[i][j] * C[j]).sum()).collect();
        let bac: f64 = (0..STAGES).map(|i| b[i] * ac[i]).sum();
        assert!((bac - 1.0 / 6.0).abs() < 1e-14, "Σ b a c = {bac}");
        let aac: Vec<f64> = (0..STAGES).map(|i| (0..STAGES).map(|j| a[i][j] * ac[j]).sum()).collect();
        let baac: f64 = (0..STAGES).map(|i| b[i] * aac[i]).sum();
        assert!((baac - 1.0 / 24.0).abs() < 1e-14, "Σ b a a c = {baac}");

        // All 200 rooted trees of order ≤ 8 (as 626 plane trees), and the method is not of
        // order 9 (so the check can fail).
        for order in 1..=8 {
            let r = worst_residual(&b, 1.0, order, &a);
            println!("b, order {order}: worst residual {r:.1e}");
            assert!(r < 1e-13, "8th-order weights fail at order {order}: {r:e}");
        }
        assert!(worst_residual(&b, 1.0, 9, &a) > 1e-6);

        // The embedded pairs: b − er is of order 5, bhh of order 3.
        let b5: Vec<f64> = (0..STAGES).map(|i| b[i] - weights(&ER)[i]).collect();
        let b5: [f64; STAGES] = b5.try_into().unwrap();
        for order in 1..=5 {
            let r = worst_residual(&b5, 1.0, order, &a);
            assert!(r < 1e-13, "5th-order weights fail at order {order}: {r:e}");
        }
        assert!(worst_residual(&b5, 1.0, 6, &a) > 1e-6);
        let b3 = weights(&BHH);
        for order in 1..=3 {
            let r = worst_residual(&b3, 1.0, order, &a);
            assert!(r < 1e-14, "3rd-order weights fail at order {order}: {r:e}");
        }
        assert!(worst_residual(&b3, 1.0, 4, &a) > 1e-6);
    }

    /// The dense output y(θ) = y0 + h Σ_i w_i(θ) k_i, written out from contd8's nested form:
    /// r1 = hΣb k, r2 = h k1 − r1, r3 = r1 − h k13 − r2, r4…r7 = hΣd k.
    fn dense_weights(theta: f64) -> [f64; STAGES] {
        let b = weights(&B);
        let d = [weights(&D4), weights(&D5), weights(&D6), weights(&D7)];
        let s = theta;
        let s1 = 1.0 - theta;
        let mut w = [0.0; STAGES];
        for i in 0..STAGES {
            let r1 = b[i];
            let r2 = if i == 0 { 1.0 } else { 0.0 } - r1;
            let r3 = r1 - if i == 12 { 1.0 } else { 0.0 } - r2;
            let tail = d[0][i] + s * (d[1][i] + s1 * (d[2][i] + s * d[3][i]));
            w[i] = s * (r1 + s1 * (r2 + s * (r3 + s1 * tail)));
        }
        w
    }

    #[test]
    fn dense_weights_satisfy_order_conditions() {
        let a = dense_matrix();
        for theta in [0.37, 0.81, 0.5, 1.0] {
            let w = dense_weights(theta);
            for order in 1..=7 {
                let r = worst_residual(&w, theta, order, &a);
                assert!(r < 1e-12, "dense output at θ = {theta} fails at order {order}: {r:e}");
            }
            if theta < 1.0 {
                assert!(worst_residual(&w, theta, 8, &a) > 1e-8, "θ = {theta}: unexpectedly of order 8");
            }
        }
    }
}
