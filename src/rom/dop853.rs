//! Dormand-Prince 8(5,3) (Hairer's DOP853) for the hybrid engine, with lazy dense output.
//!
//! The same method, coefficients and step-size controller as the
//! `differential-equations` crate's `ExplicitRungeKutta::dop853` (error
//! estimate of Hairer's DOP853, safety 0.9, step ratio clamped to [0.2, 10],
//! no growth right after a rejection, the crate's stiffness test), with two
//! differences that remove work without changing the accepted steps:
//!
//! * the three extra stages of the dense output are computed only for steps
//!   that are interpolated (a sample or a guard crossing inside the step),
//!   not for every step (they are 3 of the 15 evaluations of a step);
//! * the caller chooses the first step after a restart (see [`Dop853::restart`]);
//! * the stage sums skip the zero coefficients of the tableau.
//!
//! Interpolation uses Hairer's `CONTD8` polynomial. (The crate's evaluation
//! swaps `s` and `1 - s` in the higher-order part of the polynomial: in the
//! unit test below its dense output is off by 5e-7 where Hairer's is within
//! 1e-8, so events and samples were located on a less accurate interpolant.)

// Stage loops index the tableau and the stages by the same numbers, as in the papers.
#![allow(clippy::needless_range_loop)]

use super::phase::Phase;
use differential_equations::error::Error;
use differential_equations::interpolate::Interpolation;
use differential_equations::ode::ODE;

/// The Butcher tableau of DOP853 with its dense-output extension (also the
/// continuation's variational integrator, `crate::continuation::flow`).
pub(crate) struct Tableau {
    pub(crate) c: [f64; 16],
    pub(crate) a: [[f64; 16]; 16],
    pub(crate) b: [f64; 12],
    pub(crate) bh: [f64; 12],
    pub(crate) er: [f64; 12],
    pub(crate) bi7: [[f64; 16]; 16],
}

/// The coefficients of Hairer's `dop853.f` (as in `differential-equations`' tableau).
pub(crate) fn tableau() -> Tableau {
    let mut c = [0.0; 16];
    let mut a = [[0.0; 16]; 16];
    let mut b = [0.0; 12];
    let mut bh = [0.0; 12];
    let mut bi7 = [[0.0; 16]; 16];
    let mut er = [0.0; 12];
    nodes(&mut c);
    stages_1(&mut a);
    stages_2(&mut a);
    weights(&mut b, &mut bh, &mut er);
    dense(&mut bi7);
    Tableau {
        c,
        a,
        b,
        bh,
        er,
        bi7,
    }
}

/// The nodes c of the stages (those of the dense output included).
#[allow(clippy::excessive_precision, clippy::inconsistent_digit_grouping)]
fn nodes(c: &mut [f64; 16]) {
    c[0] = 0.0;
    c[1] = 5.260_015_195_876_773E-2;
    c[2] = 7.890_022_793_815_16E-2;
    c[3] = 1.183_503_419_072_274E-1;
    c[4] = 2.816_496_580_927_726E-1;
    c[5] = 3.333_333_333_333_333E-1;
    c[6] = 0.25E+00;
    c[7] = 3.076_923_076_923_077E-1;
    c[8] = 6.512_820_512_820_513E-1;
    c[9] = 0.6E+00;
    c[10] = 8.571_428_571_428_571E-1;
    c[11] = 1.0;
    c[13] = 0.1E+00;
    c[14] = 0.2E+00;
    c[15] = 7.777_777_777_777_778E-1;
}

/// The stage coefficients a, first half.
#[allow(clippy::excessive_precision, clippy::inconsistent_digit_grouping)]
fn stages_1(a: &mut [[f64; 16]; 16]) {
    a[1][0] = 5.260_015_195_876_773E-2;
    a[2][0] = 1.972_505_698_453_79E-2;
    a[2][1] = 5.917_517_095_361_37E-2;
    a[3][0] = 2.958_758_547_680_685E-2;
    a[3][1] = 0.0;
    a[3][2] = 8.876_275_643_042_054E-2;
    a[4][0] = 2.413_651_341_592_667E-1;
    a[4][1] = 0.0;
    a[4][2] = -8.845_494_793_282_861E-1;
    a[4][3] = 9.248_340_032_617_92E-1;
    a[5][0] = 3.703_703_703_703_703_5E-2;
    a[5][1] = 0.0;
    a[5][2] = 0.0;
    a[5][3] = 1.708_286_087_294_738_6E-1;
    a[5][4] = 1.254_676_875_668_224_2E-1;
    a[6][0] = 3.7109375E-2;
    a[6][1] = 0.0;
    a[6][2] = 0.0;
    a[6][3] = 1.702_522_110_195_440_5E-1;
    a[6][4] = 6.021_653_898_045_596E-2;
    a[6][5] = -1.7578125E-2;
    a[7][0] = 3.709_200_011_850_479E-2;
    a[7][1] = 0.0;
    a[7][2] = 0.0;
    a[7][3] = 1.703_839_257_122_399_8E-1;
    a[7][4] = 1.072_620_304_463_732_8E-1;
    a[7][5] = -1.531_943_774_862_440_2E-2;
    a[7][6] = 8.273_789_163_814_023E-3;
    a[8][0] = 6.241_109_587_160_757E-1;
    a[8][1] = 0.0;
    a[8][2] = 0.0;
    a[8][3] = -3.360_892_629_446_941_4;
    a[8][4] = -8.682_193_468_417_26E-1;
    a[8][5] = 2.759_209_969_944_671E1;
    a[8][6] = 2.015_406_755_047_789_4E1;
    a[8][7] = -4.348_988_418_106_996E1;
    a[9][0] = 4.776_625_364_382_643_4E-1;
    a[9][1] = 0.0;
    a[9][2] = 0.0;
    a[9][3] = -2.488_114_619_971_667_7;
    a[9][4] = -5.902_908_268_368_43E-1;
    a[9][5] = 2.123_005_144_818_119_3E1;
    a[9][6] = 1.527_923_363_288_242_3E1;
    a[9][7] = -3.328_821_096_898_486E1;
    a[9][8] = -2.033_120_170_850_862_7E-2;
}

/// The stage coefficients a, second half (the dense output's stages included).
#[allow(clippy::excessive_precision, clippy::inconsistent_digit_grouping)]
fn stages_2(a: &mut [[f64; 16]; 16]) {
    a[10][0] = -9.371_424_300_859_873E-1;
    a[10][1] = 0.0;
    a[10][2] = 0.0;
    a[10][3] = 5.186_372_428_844_064;
    a[10][4] = 1.091_437_348_996_729_5;
    a[10][5] = -8.149_787_010_746_927;
    a[10][6] = -1.852_006_565_999_696E1;
    a[10][7] = 2.273_948_709_935_050_5E1;
    a[10][8] = 2.493_605_552_679_652_3;
    a[10][9] = -3.046_764_471_898_219_6;
    a[11][0] = 2.273_310_147_516_538;
    a[11][1] = 0.0;
    a[11][2] = 0.0;
    a[11][3] = -1.053_449_546_673_725E1;
    a[11][4] = -2.000_872_058_224_862_5;
    a[11][5] = -1.795_893_186_311_88E1;
    a[11][6] = 2.794_888_452_941_996E1;
    a[11][7] = -2.858_998_277_135_023_5;
    a[11][8] = -8.872_856_933_530_63;
    a[11][9] = 1.236_056_717_579_430_3E1;
    a[11][10] = 6.433_927_460_157_636E-1;
    a[13][0] = 5.616_750_228_304_795_4E-2;
    a[13][6] = 2.535_002_102_166_248_3E-1;
    a[13][7] = -2.462_390_374_708_025E-1;
    a[13][8] = -1.241_914_232_638_163_7E-1;
    a[13][9] = 1.532_917_982_787_656_8E-1;
    a[13][10] = 8.201_052_295_634_69E-3;
    a[13][11] = 7.567_897_660_545_699E-3;
    a[13][12] = -8.298E-3;
    a[14][0] = 3.183_464_816_350_214E-2;
    a[14][5] = 2.830_090_967_236_677_6E-2;
    a[14][6] = 5.354_198_830_743_856_6E-2;
    a[14][7] = -5.492_374_857_139_099E-2;
    a[14][10] = -1.083_473_286_972_493_2E-4;
    a[14][11] = 3.825_710_908_356_584E-4;
    a[14][12] = -3.404_650_086_874_045_6E-4;
    a[14][13] = 1.413_124_436_746_325E-1;
    a[15][0] = -4.288_963_015_837_919_4E-1;
    a[15][5] = -4.697_621_415_361_164;
    a[15][6] = 7.683_421_196_062_599;
    a[15][7] = 4.068_989_818_397_11;
    a[15][8] = 3.567_271_874_552_811E-1;
    a[15][12] = -1.399_024_165_159_014_5E-3;
    a[15][13] = 2.947_514_789_152_772_4;
    a[15][14] = -9.150_958_472_179_87;
}

/// The weights b of the 8th-order solution, bh and er of the error estimates.
#[allow(clippy::excessive_precision, clippy::inconsistent_digit_grouping)]
fn weights(b: &mut [f64; 12], bh: &mut [f64; 12], er: &mut [f64; 12]) {
    b[0] = 5.429_373_411_656_876_5E-2;
    b[1] = 0.0;
    b[2] = 0.0;
    b[3] = 0.0;
    b[4] = 0.0;
    b[5] = 4.450_312_892_752_409;
    b[6] = 1.891_517_899_314_500_3;
    b[7] = -5.801_203_960_010_585;
    b[8] = 3.111_643_669_578_199E-1;
    b[9] = -1.521_609_496_625_161E-1;
    b[10] = 2.013_654_008_040_303_4E-1;
    b[11] = 4.471_061_572_777_259E-2;
    bh[0] = 2.440_944_881_889_764E-1;
    bh[8] = 7.338_466_882_816_118E-1;
    bh[11] = 2.205_882_352_941_176_6E-2;
    er[0] = 1.312_004_499_419_488E-2;
    er[5] = -1.225_156_446_376_204_4;
    er[6] = -4.957_589_496_572_502E-1;
    er[7] = 1.664_377_182_454_986_4;
    er[8] = -3.503_288_487_499_736_6E-1;
    er[9] = 3.341_791_187_130_175E-1;
    er[10] = 8.192_320_648_511_571E-2;
    er[11] = -2.235_530_786_388_629_4E-2;
}

/// The coefficients of the dense output's interpolation polynomial.
#[allow(clippy::excessive_precision, clippy::inconsistent_digit_grouping)]
fn dense(bi7: &mut [[f64; 16]; 16]) {
    bi7[4][0] = -8.428_938_276_109_013;
    bi7[4][5] = 5.667_149_535_193_777E-1;
    bi7[4][6] = -3.068_949_945_949_891_7;
    bi7[4][7] = 2.384_667_656_512_07;
    bi7[4][8] = 2.117_034_582_445_028;
    bi7[4][9] = -8.713_915_837_779_73E-1;
    bi7[4][10] = 2.240_437_430_260_788_3;
    bi7[4][11] = 6.315_787_787_694_688E-1;
    bi7[4][12] = -8.899_033_645_133_331E-2;
    bi7[4][13] = 1.814_850_552_085_472_7E1;
    bi7[4][14] = -9.194_632_392_478_356;
    bi7[4][15] = -4.436_036_387_594_894;
    bi7[5][0] = 1.042_750_864_257_913_4E1;
    bi7[5][5] = 2.422_834_917_752_581_7E2;
    bi7[5][6] = 1.652_004_517_172_702_8E2;
    bi7[5][7] = -3.745_467_547_226_902E2;
    bi7[5][8] = -2.211_366_685_312_530_6E1;
    bi7[5][9] = 7.733_432_668_472_264;
    bi7[5][10] = -3.067_408_473_108_939_8E1;
    bi7[5][11] = -9.332_130_526_430_229;
    bi7[5][12] = 1.569_723_812_177_084_5E1;
    bi7[5][13] = -3.113_940_321_956_517_8E1;
    bi7[5][14] = -9.352_924_358_844_48;
    bi7[5][15] = 3.581_684_148_639_408E1;
    bi7[6][0] = 1.998_505_324_200_243_3E1;
    bi7[6][5] = -3.870_373_087_493_518E2;
    bi7[6][6] = -1.891_781_381_951_675_8E2;
    bi7[6][7] = 5.278_081_592_054_236E2;
    bi7[6][8] = -1.157_390_253_995_963E1;
    bi7[6][9] = 6.881_232_694_696_3;
    bi7[6][10] = -1.000_605_096_691_083_8;
    bi7[6][11] = 7.777_137_798_053_443E-1;
    bi7[6][12] = -2.778_205_752_353_508;
    bi7[6][13] = -6.019_669_523_126_412E1;
    bi7[6][14] = 8.432_040_550_667_716E1;
    bi7[6][15] = 1.199_229_113_618_279E1;
    bi7[7][0] = -2.569_393_346_270_375E1;
    bi7[7][5] = -1.541_897_486_902_364_3E2;
    bi7[7][6] = -2.315_293_791_760_455E2;
    bi7[7][7] = 3.576_391_179_106_141E2;
    bi7[7][8] = 9.340_532_418_362_432E1;
    bi7[7][9] = -3.745_832_313_645_163E1;
    bi7[7][10] = 1.040_996_495_089_623E2;
    bi7[7][11] = 2.984_029_342_666_05E1;
    bi7[7][12] = -4.353_345_659_001_114E1;
    bi7[7][13] = 9.632_455_395_918_828E1;
    bi7[7][14] = -3.917_726_167_561_544E1;
    bi7[7][15] = -1.497_268_362_579_856_4E2;
}

/// `y += alpha * x`, component by component.
#[inline(always)]
fn axpy<const N: usize>(y: &mut Phase<N>, alpha: f64, x: &Phase<N>) {
    for i in 0..N {
        y.q[i] += alpha * x.q[i];
        y.v[i] += alpha * x.v[i];
    }
}

/// `y *= alpha`.
#[inline(always)]
fn scale<const N: usize>(y: &mut Phase<N>, alpha: f64) {
    for i in 0..N {
        y.q[i] *= alpha;
        y.v[i] *= alpha;
    }
}

fn zeros<const N: usize>() -> Phase<N> {
    Phase {
        q: [0.0; N],
        v: [0.0; N],
    }
}

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The step size fell below 1e-14 times the last accepted one.
    StepSize(f64),
    /// Hairer's stiffness test fired 15 times.
    Stiffness(f64),
}

/// The integrator's state between steps.
pub struct Dop853<'a, F, const N: usize> {
    ode: &'a F,
    tab: Tableau,
    rtol: f64,
    atol: f64,
    h_max: f64,
    /// Current time and state (the end of the last accepted step).
    t: f64,
    y: Phase<N>,
    /// Derivative at `(t, y)`.
    f: Phase<N>,
    /// Start of the last accepted step.
    t_prev: f64,
    y_prev: Phase<N>,
    /// Its length.
    h_prev: f64,
    /// Proposed next step.
    h: f64,
    /// Stages of the last accepted step (`k[12]` is the derivative at its end,
    /// `k[13..16]` the dense-output stages once computed).
    k: [Phase<N>; 16],
    cont: [Phase<N>; 8],
    dense_ready: bool,
    last_rejected: bool,
    steps: u64,
    stiff: u32,
    non_stiff: u32,
}

impl<'a, F: ODE<f64, Phase<N>>, const N: usize> Dop853<'a, F, N> {
    /// A new integrator for `ode` with scalar tolerances and largest step (`inf`: none).
    pub fn new(ode: &'a F, rtol: f64, atol: f64, h_max: f64) -> Self {
        Dop853 {
            ode,
            tab: tableau(),
            rtol,
            atol,
            h_max,
            t: 0.0,
            y: zeros(),
            f: zeros(),
            t_prev: 0.0,
            y_prev: zeros(),
            h_prev: 0.0,
            h: 0.0,
            k: [zeros(); 16],
            cont: [zeros(); 8],
            dense_ready: false,
            last_rejected: false,
            steps: 0,
            stiff: 0,
            non_stiff: 0,
        }
    }

    /// (Re)starts at `(t, y)` with first step `h0` (one evaluation).
    pub fn restart(&mut self, t: f64, y: &Phase<N>, h0: f64) {
        self.t = t;
        self.y = *y;
        self.ode.diff(t, y, &mut self.f);
        self.t_prev = t;
        self.y_prev = *y;
        self.h = h0.min(self.h_max);
        self.stiff = 0;
        self.last_rejected = false;
        self.dense_ready = false;
    }

    /// Time of the current state.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn y(&self) -> &Phase<N> {
        &self.y
    }

    /// Start of the last accepted step.
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    /// State at the start of the last accepted step.
    pub fn y_prev(&self) -> &Phase<N> {
        &self.y_prev
    }

    /// The proposed next step.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Overrides the proposed next step.
    pub fn set_h(&mut self, h: f64) {
        self.h = h;
    }

    /// Attempts one step of the proposed size: `Ok(true)` if accepted (the
    /// state advanced), `Ok(false)` if rejected (the proposal shrank).
    pub fn step(&mut self) -> Result<bool, StepError> {
        if self.h.abs() < self.h_prev.abs() * 1e-14 {
            return Err(StepError::StepSize(self.t));
        }
        self.steps += 1;
        let h = self.h;
        let tab = &self.tab;
        let k = &mut self.k;
        k[0] = self.f;
        let mut y_stage = self.y;
        for i in 1..12 {
            y_stage = self.y;
            for j in 0..i {
                if tab.a[i][j] != 0.0 {
                    axpy(&mut y_stage, tab.a[i][j] * h, &k[j]);
                }
            }
            self.ode.diff(self.t + tab.c[i] * h, &y_stage, &mut k[i]);
        }
        let mut yseg = zeros();
        for i in 0..12 {
            if tab.b[i] != 0.0 {
                axpy(&mut yseg, tab.b[i], &k[i]);
            }
        }
        let mut y_new = self.y;
        axpy(&mut y_new, h, &yseg);
        let t_new = self.t + h;
        // Error estimate (Hairer's: 8th-order against 5th and 3rd).
        let mut e5 = zeros();
        for j in 0..12 {
            if tab.er[j] != 0.0 {
                axpy(&mut e5, tab.er[j], &k[j]);
            }
        }
        let mut e3 = yseg;
        for j in 0..12 {
            if tab.bh[j] != 0.0 {
                axpy(&mut e3, -tab.bh[j], &k[j]);
            }
        }
        let (mut err5, mut err3) = (0.0, 0.0);
        let mut weigh = |y0: f64, y1: f64, a: f64, b: f64| {
            let sk = self.atol + self.rtol * y0.abs().max(y1.abs());
            err5 += (a / sk) * (a / sk);
            err3 += (b / sk) * (b / sk);
        };
        for i in 0..N {
            weigh(self.y.q[i], y_new.q[i], e5.q[i], e3.q[i]);
        }
        for i in 0..N {
            weigh(self.y.v[i], y_new.v[i], e5.v[i], e3.v[i]);
        }
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        let err = h.abs() * err5 * (1.0 / (deno * (2 * N) as f64)).sqrt();
        let mut fac = (0.9 * err.powf(-1.0 / 8.0)).clamp(0.2, 10.0);
        if fac.is_nan() {
            fac = 0.2;
        }
        let accepted = err <= 1.0;
        if accepted {
            let mut f_new = zeros();
            self.ode.diff(t_new, &y_new, &mut f_new);
            if self.steps % 100 == 0 {
                let num = dist2(&yseg, &k[11]);
                let den = dist2(&f_new, &y_stage);
                if den > 0.0 {
                    if h * (num / den).sqrt() > 6.1 {
                        self.non_stiff = 0;
                        self.stiff += 1;
                        if self.stiff == 15 {
                            return Err(StepError::Stiffness(self.t));
                        }
                    }
                } else {
                    self.non_stiff += 1;
                    if self.non_stiff == 6 {
                        self.stiff = 0;
                    }
                }
            }
            k[12] = f_new;
            self.dense_ready = false;
            self.t_prev = self.t;
            self.y_prev = self.y;
            self.h_prev = h;
            self.t = t_new;
            self.y = y_new;
            self.f = f_new;
            if self.last_rejected {
                self.last_rejected = false;
                fac = fac.min(1.0);
            }
        } else {
            self.last_rejected = true;
        }
        self.h = (h * fac).min(self.h_max);
        Ok(accepted)
    }

    /// The dense-output coefficients of the last accepted step (three more evaluations).
    fn prepare_dense(&mut self) {
        let tab = &self.tab;
        let h = self.h_prev;
        let (y0, y1) = (self.y_prev, self.y);
        for i in 13..16 {
            let mut y_stage = y0;
            for j in 0..i {
                if tab.a[i][j] != 0.0 {
                    axpy(&mut y_stage, tab.a[i][j] * h, &self.k[j]);
                }
            }
            let mut ki = zeros();
            self.ode.diff(self.t_prev + tab.c[i] * h, &y_stage, &mut ki);
            self.k[i] = ki;
        }
        let mut ydiff = y1;
        axpy(&mut ydiff, -1.0, &y0);
        let mut bspl = zeros();
        axpy(&mut bspl, h, &self.k[0]);
        axpy(&mut bspl, -1.0, &ydiff);
        let mut c3 = ydiff;
        axpy(&mut c3, -h, &self.k[12]);
        axpy(&mut c3, -1.0, &bspl);
        self.cont[0] = y0;
        self.cont[1] = ydiff;
        self.cont[2] = bspl;
        self.cont[3] = c3;
        for i in 4..8 {
            let mut ci = zeros();
            for j in 0..16 {
                if tab.bi7[i][j] != 0.0 {
                    axpy(&mut ci, tab.bi7[i][j], &self.k[j]);
                }
            }
            scale(&mut ci, h);
            self.cont[i] = ci;
        }
        self.dense_ready = true;
    }
}

fn dist2<const N: usize>(a: &Phase<N>, b: &Phase<N>) -> f64 {
    let mut s = 0.0;
    for i in 0..N {
        let d = a.q[i] - b.q[i];
        s += d * d;
    }
    for i in 0..N {
        let d = a.v[i] - b.v[i];
        s += d * d;
    }
    s
}

impl<F: ODE<f64, Phase<N>>, const N: usize> Interpolation<f64, Phase<N>> for Dop853<'_, F, N> {
    fn interpolate(&mut self, t: f64) -> Result<Phase<N>, Error<f64, Phase<N>>> {
        if t < self.t_prev || t > self.t {
            return Err(Error::OutOfBounds {
                t_interp: t,
                t_prev: self.t_prev,
                t_curr: self.t,
            });
        }
        if !self.dense_ready {
            self.prepare_dense();
        }
        let s = (t - self.t_prev) / self.h_prev;
        let s1 = 1.0 - s;
        let c = &self.cont;
        Ok(hairer_poly(c, s, s1))
    }
}

/// Hairer's `CONTD8`: `c0 + s (c1 + s1 (c2 + s (c3 + s1 (c4 + s (c5 + s1 (c6 + s c7))))))`.
fn hairer_poly<const N: usize>(c: &[Phase<N>; 8], s: f64, s1: f64) -> Phase<N> {
    let mut acc = c[7];
    for (i, f) in [(6, s), (5, s1), (4, s), (3, s1), (2, s), (1, s1)] {
        scale(&mut acc, f);
        axpy(&mut acc, 1.0, &c[i]);
    }
    let mut y = c[0];
    axpy(&mut y, s, &acc);
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x'' = -x`.
    struct Oscillator;
    impl ODE<f64, Phase<1>> for Oscillator {
        fn diff(&self, _t: f64, y: &Phase<1>, dydt: &mut Phase<1>) {
            dydt.q = y.v;
            dydt.v = [-y.q[0]];
        }
    }

    #[test]
    fn integrates_and_interpolates_an_oscillator() {
        let mut m = Dop853::new(&Oscillator, 1e-10, 1e-12, f64::INFINITY);
        m.restart(0.0, &Phase { q: [1.0], v: [0.0] }, 1e-6);
        let mut worst_step: f64 = 0.0;
        let mut worst_dense: f64 = 0.0;
        while m.t() < 20.0 {
            if m.t() + m.h() > 20.0 {
                m.set_h(20.0 - m.t());
            }
            if !m.step().expect("a smooth problem") {
                continue;
            }
            worst_step = worst_step.max((m.y().q[0] - m.t().cos()).abs());
            for s in [0.1, 0.37, 0.5, 0.81] {
                let t = m.t_prev() + s * (m.t() - m.t_prev());
                let y = m.interpolate(t).expect("inside the step");
                worst_dense = worst_dense.max((y.q[0] - t.cos()).abs());
                worst_dense = worst_dense.max((y.v[0] + t.sin()).abs());
            }
        }
        assert!(worst_step < 1e-8, "step error {worst_step}");
        assert!(worst_dense < 1e-8, "dense output error {worst_dense}");
        assert!(m.interpolate(m.t() + 1.0).is_err());
    }
}
