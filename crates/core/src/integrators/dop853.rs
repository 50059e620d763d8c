//! Dormand-Prince 8(5,3) ("DOP853"): the coefficients of Hairer's code `DOP853` (Hairer,
//! Nørsett & Wanner, *Solving ODEs I*, 2nd ed., sec. II.5 (method) and II.6 (dense output,
//! `contd8`), and II.10 for the combined 5th/3rd-order error estimator).
//!
//! Stage layout (0-based): `k[0..12]` are the twelve stages of the step (`k[11]` at c = 1),
//! `k[12] = f(x + h, y1)` is the FSAL derivative, and `k[13..16]` are the three extra stages of
//! the 7th-order dense output (c14 = 0.1, c15 = 0.2, c16 = 7/9). In Hairer's Fortran the
//! same quantities live in `k1..k10`, `k2`, `k3` (stages 11, 12), `k4` (FSAL) and `k10`, `k2`,
//! `k3` again (stages 14-16).

// The constants keep all the digits of Hairer's published code so that they can be checked
// against it character by character; the compiler rounds them to the nearest f64.
#![allow(clippy::excessive_precision)]

use super::{Vector, lincomb};

/// Nodes c_i (c13 = 1 for the FSAL stage).
pub(crate) const C: [f64; 16] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510e+00,
    0.281649658092772603273242802490e+00,
    0.333333333333333333333333333333e+00,
    0.25e+00,
    0.307692307692307692307692307692e+00,
    0.651282051282051282051282051282e+00,
    0.6e+00,
    0.857142857142857142857142857142e+00,
    1.0,
    1.0,
    0.1e+00,
    0.2e+00,
    0.777777777777777777777777777778e+00,
];

/// The 8th-order (propagating) weights b_i (b2..b5 are zero).
pub(crate) const B: [f64; 12] = [
    5.42937341165687622380535766363e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    4.45031289275240888144113950566e0,
    1.89151789931450038304281599044e0,
    -5.8012039600105847814672114227e0,
    3.1116436695781989440891606237e-1,
    -1.52160949662516078556178806805e-1,
    2.01365400804030348374776537501e-1,
    4.47106157277725905176885569043e-2,
];

/// Coupling coefficients a_ij, row i holding a_i1 .. a_i(i-1); row 12 (the FSAL stage) is [`B`].
pub(crate) const A: [&[f64]; 16] = [
    &[],
    &[5.26001519587677318785587544488e-2],
    &[
        1.97250569845378994544595329183e-2,
        5.91751709536136983633785987549e-2,
    ],
    &[
        2.95875854768068491816892993775e-2,
        0.0,
        8.87627564304205475450678981324e-2,
    ],
    &[
        2.41365134159266685502369798665e-1,
        0.0,
        -8.84549479328286085344864962717e-1,
        9.24834003261792003115737966543e-1,
    ],
    &[
        3.7037037037037037037037037037e-2,
        0.0,
        0.0,
        1.70828608729473871279604482173e-1,
        1.25467687566822425016691814123e-1,
    ],
    &[
        3.7109375e-2,
        0.0,
        0.0,
        1.70252211019544039314978060272e-1,
        6.02165389804559606850219397283e-2,
        -1.7578125e-2,
    ],
    &[
        3.70920001185047927108779319836e-2,
        0.0,
        0.0,
        1.70383925712239993810214054705e-1,
        1.07262030446373284651809199168e-1,
        -1.53194377486244017527936158236e-2,
        8.27378916381402288758473766002e-3,
    ],
    &[
        6.24110958716075717114429577812e-1,
        0.0,
        0.0,
        -3.36089262944694129406857109825e0,
        -8.68219346841726006818189891453e-1,
        2.75920996994467083049415600797e1,
        2.01540675504778934086186788979e1,
        -4.34898841810699588477366255144e1,
    ],
    &[
        4.77662536438264365890433908527e-1,
        0.0,
        0.0,
        -2.48811461997166764192642586468e0,
        -5.90290826836842996371446475743e-1,
        2.12300514481811942347288949897e1,
        1.52792336328824235832596922938e1,
        -3.32882109689848629194453265587e1,
        -2.03312017085086261358222928593e-2,
    ],
    &[
        -9.3714243008598732571704021658e-1,
        0.0,
        0.0,
        5.18637242884406370830023853209e0,
        1.09143734899672957818500254654e0,
        -8.14978701074692612513997267357e0,
        -1.85200656599969598641566180701e1,
        2.27394870993505042818970056734e1,
        2.49360555267965238987089396762e0,
        -3.0467644718982195003823669022e0,
    ],
    &[
        2.27331014751653820792359768449e0,
        0.0,
        0.0,
        -1.05344954667372501984066689879e1,
        -2.00087205822486249909675718444e0,
        -1.79589318631187989172765950534e1,
        2.79488845294199600508499808837e1,
        -2.85899827713502369474065508674e0,
        -8.87285693353062954433549289258e0,
        1.23605671757943030647266201528e1,
        6.43392746015763530355970484046e-1,
    ],
    &B,
    // Dense-output stages 14, 15, 16 (Hairer's a141.., a151.., a161..).
    &[
        5.61675022830479523392909219681e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        2.53500210216624811088794765333e-1,
        -2.46239037470802489917441475441e-1,
        -1.24191423263816360469010140626e-1,
        1.5329179827876569731206322685e-1,
        8.20105229563468988491666602057e-3,
        7.56789766054569976138603589584e-3,
        -8.298e-3,
    ],
    &[
        3.18346481635021405060768473261e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        2.83009096723667755288322961402e-2,
        5.35419883074385676223797384372e-2,
        -5.49237485713909884646569340306e-2,
        0.0,
        0.0,
        -1.08347328697249322858509316994e-4,
        3.82571090835658412954920192323e-4,
        -3.40465008687404560802977114492e-4,
        1.41312443674632500278074618366e-1,
    ],
    &[
        -4.28896301583791923408573538692e-1,
        0.0,
        0.0,
        0.0,
        0.0,
        -4.69762141536116384314449447206e0,
        7.68342119606259904184240953878e0,
        4.06898981839711007970213554331e0,
        3.56727187455281109270669543021e-1,
        0.0,
        0.0,
        0.0,
        -1.39902416515901462129418009734e-3,
        2.9475147891527723389556272149e0,
        -9.15095847217987001081870187138e0,
    ],
];

/// The 3rd-order embedded weights `bhh1, bhh2, bhh3`, at stages 1, 9 and 12.
pub(crate) const BHH: [f64; 3] = [
    0.244094488188976377952755905512e+00,
    0.733846688281611857341361741547e+00,
    0.220588235294117647058823529412e-01,
];

/// The 5th-order error weights `er1, er6..er12` (zero for stages 2..5).
pub(crate) const ER: [f64; 12] = [
    0.1312004499419488073250102996e-01,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e+01,
    -0.4957589496572501915214079952e+00,
    0.1664377182454986536961530415e+01,
    -0.3503288487499736816886487290e+00,
    0.3341791187130174790297318841e+00,
    0.8192320648511571246570742613e-01,
    -0.2235530786388629525884427845e-01,
];

/// Dense-output weights `d4j, d5j, d6j, d7j` for stages j = 1..16 (zero for stages 2..5).
pub(crate) const D: [[f64; 16]; 4] = [
    [
        -0.84289382761090128651353491142e+01,
        0.0,
        0.0,
        0.0,
        0.0,
        0.56671495351937776962531783590e+00,
        -0.30689499459498916912797304727e+01,
        0.23846676565120698287728149680e+01,
        0.21170345824450282767155149946e+01,
        -0.87139158377797299206789907490e+00,
        0.22404374302607882758541771650e+01,
        0.63157877876946881815570249290e+00,
        -0.88990336451333310820698117400e-01,
        0.18148505520854727256656404962e+02,
        -0.91946323924783554000451984436e+01,
        -0.44360363875948939664310572000e+01,
    ],
    [
        0.10427508642579134603413151009e+02,
        0.0,
        0.0,
        0.0,
        0.0,
        0.24228349177525818288430175319e+03,
        0.16520045171727028198505394887e+03,
        -0.37454675472269020279518312152e+03,
        -0.22113666853125306036270938578e+02,
        0.77334326684722638389603898808e+01,
        -0.30674084731089398182061213626e+02,
        -0.93321305264302278729567221706e+01,
        0.15697238121770843886131091075e+02,
        -0.31139403219565177677282850411e+02,
        -0.93529243588444783865713862664e+01,
        0.35816841486394083752465898540e+02,
    ],
    [
        0.19985053242002433820987653617e+02,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.38703730874935176555105901742e+03,
        -0.18917813819516756882830838328e+03,
        0.52780815920542364900561016686e+03,
        -0.11573902539959630126141871134e+02,
        0.68812326946963000169666922661e+01,
        -0.10006050966910838403183860980e+01,
        0.77771377980534432092869265740e+00,
        -0.27782057523535084065932004339e+01,
        -0.60196695231264120758267380846e+02,
        0.84320405506677161018159903784e+02,
        0.11992291136182789328035130030e+02,
    ],
    [
        -0.25693933462703749003312586129e+02,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.15418974869023643374053993627e+03,
        -0.23152937917604549567536039109e+03,
        0.35763911791061412378285349910e+03,
        0.93405324183624310003907691704e+02,
        -0.37458323136451633156875139351e+02,
        0.10409964950896230045147246184e+03,
        0.29840293426660503123344363579e+02,
        -0.43533456590011143754432175058e+02,
        0.96324553959188282948394950600e+02,
        -0.39177261675615439165231486172e+02,
        -0.14972683625798562581422125276e+03,
    ],
];

/// Order of the propagating formula (the `hinit` exponent; the controller uses 1/8).
pub(crate) const ORDER: i32 = 8;

/// Function evaluations of [`attempt`] (the first stage is the cached derivative).
pub(crate) const EVALS_PER_ATTEMPT: u64 = 11;

/// Extra function evaluations of [`dense`].
pub(crate) const EVALS_PER_DENSE: u64 = 3;

/// Stage storage of one step: 12 stages, the FSAL derivative and 3 dense-output stages.
pub(crate) type Stages<const N: usize> = [Vector<N>; 16];

/// `y + h * sum_j A[I][j] k_j` for the constant row `I`: the zero coefficients are dropped and
/// the loop is unrolled at compile time (the same operations, in the same order, as
/// [`lincomb`] on the row, so the same bits).
#[inline(always)]
fn stage_input<const I: usize, const N: usize>(y: &Vector<N>, h: f64, k: &Stages<N>) -> Vector<N> {
    lincomb(y, h, A[I], &k[..I])
}

/// The stage input of row `i` (1..=11 and 13..=15), each arm unrolled on its constant row, so
/// that the stage loop has neither a coefficient loop nor a branch on zero coefficients.
#[inline(always)]
fn stage_input_of<const N: usize>(i: usize, y: &Vector<N>, h: f64, k: &Stages<N>) -> Vector<N> {
    match i {
        1 => stage_input::<1, N>(y, h, k),
        2 => stage_input::<2, N>(y, h, k),
        3 => stage_input::<3, N>(y, h, k),
        4 => stage_input::<4, N>(y, h, k),
        5 => stage_input::<5, N>(y, h, k),
        6 => stage_input::<6, N>(y, h, k),
        7 => stage_input::<7, N>(y, h, k),
        8 => stage_input::<8, N>(y, h, k),
        9 => stage_input::<9, N>(y, h, k),
        10 => stage_input::<10, N>(y, h, k),
        11 => stage_input::<11, N>(y, h, k),
        13 => stage_input::<13, N>(y, h, k),
        14 => stage_input::<14, N>(y, h, k),
        _ => stage_input::<15, N>(y, h, k),
    }
}

/// `sum_j B_j k_j` over the twelve stages (zeros dropped, unrolled; the accumulation of
/// [`lincomb`], bit for bit).
#[inline(always)]
fn b_sum<const N: usize>(k: &Stages<N>) -> Vector<N> {
    let mut acc = Vector::<N>::zeros();
    for j in 0..12 {
        if B[j] != 0.0 {
            acc.axpy(B[j], &k[j], 1.0);
        }
    }
    acc
}

/// One trial step of size `h` from (x, y) to `x1` (= x + h, passed so that the c = 1 stage
/// is evaluated exactly at the step end) with `k[0] = f(x, y)` already set. Fills
/// `k[1..12]` and returns y1 and `sum_j b_j k_j` (for [`error_norm`]; the FSAL stage `k[12]`
/// is left to the caller, after acceptance).
#[inline]
pub(crate) fn attempt<F, const N: usize>(
    f: &mut F,
    x: f64,
    x1: f64,
    y: &Vector<N>,
    h: f64,
    k: &mut Stages<N>,
) -> (Vector<N>, Vector<N>)
where
    F: FnMut(f64, &Vector<N>) -> Vector<N>,
{
    for i in 1..12 {
        let yi = stage_input_of(i, y, h, k);
        // Stage 12 (c12 = 1) is evaluated exactly at the step end x1.
        let xi = if i == 11 { x1 } else { x + C[i] * h };
        k[i] = f(xi, &yi);
    }
    let bsum = b_sum(k);
    (y + bsum * h, bsum)
}

/// Hairer's combined 5th/3rd-order error estimate of `DOP853` (sec. II.10):
/// `err = |h| e5^2 / sqrt(N (e5^2 + 0.01 e3^2))` with `e5, e3` the scaled Euclidean norms of
/// the two embedded differences and `sc_i = atol + rtol max(|y0_i|, |y1_i|)`; `bsum` is
/// `sum_j b_j k_j` as [`attempt`] returns it.
#[inline]
pub(crate) fn error_norm<const N: usize>(
    y0: &Vector<N>,
    y1: &Vector<N>,
    h: f64,
    k: &Stages<N>,
    bsum: &Vector<N>,
    rtol: f64,
    atol: f64,
) -> f64 {
    let mut err5 = 0.0;
    let mut err3 = 0.0;
    for i in 0..N {
        let sk = atol + rtol * y0[i].abs().max(y1[i].abs());
        let mut e5 = 0.0;
        for j in 0..12 {
            // Dropping the zero weights (er2..er5) changes no finite sum.
            if ER[j] != 0.0 {
                e5 += ER[j] * k[j][i];
            }
        }
        let e3 = bsum[i] - BHH[0] * k[0][i] - BHH[1] * k[8][i] - BHH[2] * k[11][i];
        err3 += (e3 / sk) * (e3 / sk);
        err5 += (e5 / sk) * (e5 / sk);
    }
    let mut deno = err5 + 0.01 * err3;
    if deno <= 0.0 {
        deno = 1.0;
    }
    h.abs() * err5 * (1.0 / (N.max(1) as f64 * deno)).sqrt()
}

/// The three extra stages and the coefficients of the 7th-order dense output (`contd8`), given
/// the 13 first stages (`k[12] = f(x + h, y1)`). Returns `[y0, y1 - y0, bspl, ydiff - h f1 -
/// bspl, h sum d4j k_j, h sum d5j k_j, h sum d6j k_j, h sum d7j k_j]` with
/// `bspl = h f0 - (y1 - y0)`.
#[inline]
pub(crate) fn dense<F, const N: usize>(
    f: &mut F,
    x: f64,
    y0: &Vector<N>,
    y1: &Vector<N>,
    h: f64,
    k: &mut Stages<N>,
) -> [Vector<N>; 8]
where
    F: FnMut(f64, &Vector<N>) -> Vector<N>,
{
    for i in 13..16 {
        let yi = stage_input_of(i, y0, h, k);
        k[i] = f(x + C[i] * h, &yi);
    }
    let ydiff = y1 - y0;
    let bspl = k[0] * h - ydiff;
    let c3 = ydiff - k[12] * h - bspl;
    let zero = Vector::<N>::zeros();
    [
        *y0,
        ydiff,
        bspl,
        c3,
        lincomb(&zero, h, &D[0], &k[..]),
        lincomb(&zero, h, &D[1], &k[..]),
        lincomb(&zero, h, &D[2], &k[..]),
        lincomb(&zero, h, &D[3], &k[..]),
    ]
}

/// One fixed step of the 8th-order formula from (x, y) (12 evaluations), for order tests.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn fixed_step<F, const N: usize>(f: &mut F, x: f64, y: &Vector<N>, h: f64) -> Vector<N>
where
    F: FnMut(f64, &Vector<N>) -> Vector<N>,
{
    let mut k = [Vector::<N>::zeros(); 16];
    k[0] = f(x, y);
    attempt(f, x, x + h, y, h, &mut k).0
}
