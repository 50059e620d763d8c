//! Runge-Kutta-Nyström 12(10) of Dormand, El-Mikkawy & Prince, "High-order embedded
//! Runge-Kutta-Nyström formulae", *IMA Journal of Numerical Analysis* 7 (1987) 423-430: a
//! 17-stage pair for second-order equations r'' = a(x, r) whose acceleration does not depend
//! on the velocity (Hairer, Nørsett & Wanner, *Solving ODEs I*, sec. II.14, for the method
//! class and its order conditions).
//!
//! One step from (r, v) with stages k_i = a(x + c_i h, r + c_i h v + h² sum_j a_ij k_j):
//! r1 = r + h v + h² sum_i bhat_i k_i, v1 = v + h sum_i bphat_i k_i (12th order); the 10th-order
//! weights b, bp give the error estimate. The first stage is the acceleration at the step's
//! start, which is the derivative the solver caches from the end of the previous step, so a
//! step costs 16 new evaluations plus one at its end (17 in all).
//!
//! The state is y = (r, v) of size N = 2M, and the right-hand side f(x, y) = (v, a(x, r)) of the
//! rest of the crate: only its second half is read, and the stages pass the step's initial
//! velocity in the velocity slots (the acceleration must not depend on it).

// The constants keep the 22 digits of the published table; the compiler rounds them to f64.
#![allow(clippy::excessive_precision)]

use super::Vector;

/// Number of stages.
pub(crate) const STAGES: usize = 17;

/// Nodes c_i.
pub(crate) const C: [f64; STAGES] = [
    0.0,
    2.0e-2,
    4.0e-2,
    1.0e-1,
    1.333333333333333333333e-1,
    1.6e-1,
    5.0e-2,
    2.0e-1,
    2.5e-1,
    3.333333333333333333333e-1,
    5.0e-1,
    5.555555555555555555556e-1,
    7.5e-1,
    8.571428571428571428571e-1,
    9.452162222720143401300e-1,
    1.0,
    1.0,
];

/// Coupling coefficients a_ij, row i holding a_i1 .. a_i(i-1) (a_i2 is zero from row 4 on).
pub(crate) const A: [&[f64]; STAGES] = [
    &[],
    &[2.0e-4],
    &[2.666666666666666666667e-4, 5.333333333333333333333e-4],
    &[
        2.916666666666666666667e-3,
        -4.166666666666666666667e-3,
        6.25e-3,
    ],
    &[
        1.646090534979423868313e-3,
        0.0,
        5.486968449931412894376e-3,
        1.755829903978052126200e-3,
    ],
    &[
        1.9456e-3,
        0.0,
        7.151746031746031746032e-3,
        2.912711111111111111111e-3,
        7.899428571428571428571e-4,
    ],
    &[
        5.6640625e-4,
        0.0,
        8.809730489417989417989e-4,
        -4.369212962962962962963e-4,
        3.390066964285714285714e-4,
        -9.946469907407407407407e-5,
    ],
    &[
        3.083333333333333333333e-3,
        0.0,
        0.0,
        1.777777777777777777778e-3,
        2.7e-3,
        1.578282828282828282828e-3,
        1.086060606060606060606e-2,
    ],
    &[
        3.651839374801129713751e-3,
        0.0,
        3.965171714072343066176e-3,
        3.197258262930628223501e-3,
        8.221467306855435369687e-3,
        -1.313092695957237983620e-3,
        9.771586968064867815626e-3,
        3.755769069232833794879e-3,
    ],
    &[
        3.707241068718500810196e-3,
        0.0,
        5.082045854555285980761e-3,
        1.174708002175412044736e-3,
        -2.114762991512699149962e-2,
        6.010463698107880812226e-2,
        2.010573476850618818467e-2,
        -2.835075012293358084304e-2,
        1.487956891858193275559e-2,
    ],
    &[
        3.512537656073344153113e-2,
        0.0,
        -8.615749195138479103406e-3,
        -5.791448051007916521676e-3,
        1.945554823782615842394e0,
        -3.435123867456513596368e0,
        -1.093070110747522175839e-1,
        2.349638311899516639432e0,
        -7.560094086870229780272e-1,
        1.095289722215692642465e-1,
    ],
    &[
        2.052779253748249665097e-2,
        0.0,
        -7.286446764480179917782e-3,
        -2.115355607961840240693e-3,
        9.275807968723522242568e-1,
        -1.652282484425736679073e0,
        -2.107956300568656981919e-2,
        1.206536432620787154477e0,
        -4.137144770010661413247e-1,
        9.079873982809653759568e-2,
        5.355552600533985049169e-3,
    ],
    &[
        -1.432407887554551504589e-1,
        0.0,
        1.252870377309181727785e-2,
        6.826019163969827128681e-3,
        -4.799555395574387265502e0,
        5.698625043951941433792e0,
        7.553430369523645222494e-1,
        -1.275548785828108371754e-1,
        -1.960592605111738432891e0,
        9.185609056635262409762e-1,
        -2.388008550528443105348e-1,
        1.591108135723421551387e-1,
    ],
    &[
        8.045019205520489486972e-1,
        0.0,
        -1.665852706701124517785e-2,
        -2.141583404262973481173e-2,
        1.682723592896246587020e1,
        -1.117283535717609792679e1,
        -3.377159297226323741489e0,
        -1.524332665536084564618e1,
        1.717983573821541656202e1,
        -5.437719239823994645354e0,
        1.387867161836465575513e0,
        -5.925827732652811653477e-1,
        2.960387317129735279616e-2,
    ],
    &[
        -9.132967666973580820963e-1,
        0.0,
        2.411272575780517839245e-3,
        1.765812269386174198207e-2,
        -1.485164977972038382461e1,
        2.158970867004575600308e0,
        3.997915583117879901153e0,
        2.843415180023223189845e1,
        -2.525936435494159843788e1,
        7.733878542362237365534e0,
        -1.891302894847867461038e0,
        1.001484507022471780367e0,
        4.641199599109051905105e-3,
        1.121875502214895703398e-2,
    ],
    &[
        -2.751962972055939382061e-1,
        0.0,
        3.661188877915492013423e-2,
        9.789519688231562624651e-3,
        -1.229306234588621030421e1,
        1.420722645393790269429e1,
        1.586647690678953683225e0,
        2.457773532759594543903e0,
        -8.935193694403271905523e0,
        4.373672731613406948393e0,
        -1.834718176544949163043e0,
        1.159208528906149120781e0,
        -1.729025316538392215180e-2,
        1.932597790446076667276e-2,
        5.204442937554993111849e-3,
    ],
    &[
        1.307639184740405758800e0,
        0.0,
        1.736410918974584186709e-2,
        -1.854445645426579502436e-2,
        1.481152203286772689685e1,
        9.383176308482470907879e0,
        -5.228426199944542254147e0,
        -4.895128052584765080401e1,
        3.829709603433792256258e1,
        -1.058738133697597970916e1,
        2.433230437622627635851e0,
        -1.045340604257544428487e0,
        7.177320950867259451982e-2,
        2.162210970808278269055e-3,
        7.009595759602514236993e-3,
        0.0,
    ],
];

/// 12th-order position weights bhat_i.
pub(crate) const BHAT: [f64; STAGES] = [
    1.212786851718541497689e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    8.629746251568874443638e-2,
    2.525469581187147194323e-1,
    -1.974186799326823033583e-1,
    2.031869190789725908093e-1,
    -2.077580807771491661219e-2,
    1.096780487450201362501e-1,
    3.806513252646650573449e-2,
    1.163406880432422964409e-2,
    4.658029704024878686936e-3,
    0.0,
    0.0,
];

/// 12th-order velocity weights bphat_i.
pub(crate) const BPHAT: [f64; STAGES] = [
    1.212786851718541497689e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    9.083943422704078361724e-2,
    3.156836976483933992904e-1,
    -2.632249065769097378111e-1,
    3.047803786184588862139e-1,
    -4.155161615542983322439e-2,
    2.467756096762953065628e-1,
    1.522605301058660229380e-1,
    8.143848163026960750865e-2,
    8.502571193890811280080e-2,
    -9.155189630077962873141e-3,
    2.5e-2,
];

/// 10th-order position weights b_i.
pub(crate) const B: [f64; STAGES] = [
    1.700870190700699175275e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    7.225933593083140694886e-2,
    3.720261773267530453882e-1,
    -4.018211450093035214393e-1,
    3.354550683013516666966e-1,
    -1.313065010753318084303e-1,
    1.894319066160486527227e-1,
    2.684080204002904790537e-2,
    1.630566560591792389352e-2,
    3.799988356696594561666e-3,
    0.0,
    0.0,
];

/// 10th-order velocity weights bp_i.
pub(crate) const BP: [f64; STAGES] = [
    1.700870190700699175275e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    7.606245887455937573564e-2,
    4.650327216584413067353e-1,
    -5.357615266790713619191e-1,
    5.031826024520275000449e-1,
    -2.626130021506636168606e-1,
    4.262217898861094686260e-1,
    1.073632081601161916215e-1,
    1.141396592414254672546e-1,
    6.936338665004867700906e-2,
    2.0e-2,
    0.0,
];

/// Order of the propagating formula (for `hinit`).
pub(crate) const ORDER: i32 = 12;

/// New function evaluations of [`attempt`] (the first stage is the cached derivative).
pub(crate) const EVALS_PER_ATTEMPT: u64 = (STAGES - 1) as u64;

/// One trial step of size `h` from (x, y = (r, v)) with `f0 = f(x, y)`: returns the
/// 12th-order y1 and the scaled RMS error of the 10th-order estimate (Hairer's norm with
/// `sc_i = atol + rtol max(|y0_i|, |y1_i|)`).
#[inline]
pub(crate) fn attempt<F, const N: usize>(
    f: &mut F,
    x: f64,
    y: &Vector<N>,
    f0: &Vector<N>,
    h: f64,
    rtol: f64,
    atol: f64,
) -> (Vector<N>, f64)
where
    F: FnMut(f64, &Vector<N>) -> Vector<N>,
{
    let m = N / 2;
    let h2 = h * h;
    // Accelerations of the stages in the second half of each f (the first is ignored).
    let mut k = [Vector::<N>::zeros(); STAGES];
    k[0] = *f0;
    for i in 1..STAGES {
        // sum_j a_ij k_j, accumulated stage by stage over all components at once (the inner
        // loop over the components unrolls; the skipped zeros are exact).
        let mut s = Vector::<N>::zeros();
        for (aj, kj) in A[i].iter().zip(&k[..i]) {
            if *aj != 0.0 {
                for d in m..N {
                    s[d] += aj * kj[d];
                }
            }
        }
        let mut yi = *y;
        let ch = C[i] * h;
        for d in 0..m {
            yi[d] = y[d] + ch * y[m + d] + h2 * s[m + d];
        }
        k[i] = f(x + ch, &yi);
    }
    let mut y1 = *y;
    let mut err = 0.0;
    let (mut ph, mut pl, mut vh, mut vl) = (
        Vector::<N>::zeros(),
        Vector::<N>::zeros(),
        Vector::<N>::zeros(),
        Vector::<N>::zeros(),
    );
    for (j, kj) in k.iter().enumerate() {
        for d in m..N {
            let a = kj[d];
            ph[d] += BHAT[j] * a;
            pl[d] += B[j] * a;
            vh[d] += BPHAT[j] * a;
            vl[d] += BP[j] * a;
        }
    }
    for d in 0..m {
        let e = m + d;
        y1[d] = y[d] + h * y[e] + h2 * ph[e];
        y1[e] = y[e] + h * vh[e];
        let sr = atol + rtol * y[d].abs().max(y1[d].abs());
        let sv = atol + rtol * y[e].abs().max(y1[e].abs());
        let er = h2 * (ph[e] - pl[e]) / sr;
        let ev = h * (vh[e] - vl[e]) / sv;
        err += er * er + ev * ev;
    }
    (y1, (err / N.max(1) as f64).sqrt())
}

/// One fixed step from (x, y) (17 evaluations), for order tests.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn fixed_step<F, const N: usize>(f: &mut F, x: f64, y: &Vector<N>, h: f64) -> Vector<N>
where
    F: FnMut(f64, &Vector<N>) -> Vector<N>,
{
    let f0 = f(x, y);
    attempt(f, x, y, &f0, h, 1.0, 1.0).0
}
